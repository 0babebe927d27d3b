#include "io/val3_writer.h"

#include <cctype>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "io/atomic_file.h"
#include "io/error.h"

namespace bodyspace::io {

bool Val3Options::IsValid(std::string* error) const {
  if (counter_bits < 1 || counter_bits > 31) {
    if (error != nullptr) *error = "counter_bits: must be in [1, 31]";
    return false;
  }
  if (!(speed_percent > 0.0 && speed_percent <= 100.0)) {
    if (error != nullptr) *error = "speed_percent: must be in (0, 100]";
    return false;
  }
  return true;
}

bool IsValidVal3Name(const std::string& name, int max_length) {
  if (name.empty() || static_cast<int>(name.size()) > max_length) return false;
  if (!std::isalpha(static_cast<unsigned char>(name[0]))) return false;
  for (char c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') return false;
  }
  return true;
}

bool IsValidVal3ApplicationName(const std::string& name) {
  if (name.empty() || !std::isalpha(static_cast<unsigned char>(name[0]))) return false;
  for (char c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c))) return false;
  }
  return true;
}

std::string Val3ApplicationName(const std::string& arm) {
  std::string out = "bs";
  bool upper = true;
  for (char c : arm) {
    if (std::isalnum(static_cast<unsigned char>(c))) {
      out += upper ? static_cast<char>(std::toupper(static_cast<unsigned char>(c))) : c;
      upper = false;
    } else {
      upper = true;
    }
  }
  return out;
}

namespace {

constexpr double kDeg = 180.0 / M_PI;

std::string Num(double v) {
  std::ostringstream s;
  s << std::setprecision(10) << v;
  return s.str();
}

std::string Subst(std::string pattern, int bit, int peer) {
  auto replace = [&](const std::string& key, const std::string& value) {
    for (std::size_t p = pattern.find(key); p != std::string::npos; p = pattern.find(key)) {
      pattern.replace(p, key.size(), value);
    }
  };
  replace("%1", std::to_string(bit));
  replace("%2", std::to_string(peer));
  return pattern;
}

std::string Header(const char* root, const char* ns) {
  return std::string("<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<") + root +
         " xmlns=\"http://www.staubli.com/robotics/VAL3/" + ns +
         "\" xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\">\n";
}

std::string ProgramFile(const std::string& name, const std::string& parameters,
                        const std::string& locals, const std::string& code) {
  std::ostringstream s;
  s << Header("Programs", "Program/2") << "  <Program name=\"" << name << "\">\n";
  s << "    <Parameters xmlns=\"http://www.staubli.com/robotics/VAL3/Param/1\">" << parameters
    << "</Parameters>\n";
  s << "    <Locals>" << locals << "</Locals>\n";
  s << "    <Code><![CDATA[" << code << "]]></Code>\n  </Program>\n</Programs>\n";
  return s.str();
}

std::string JointValue(int key, const ProgramJoints& q) {
  std::ostringstream s;
  s << "        <Value key=\"" << key << "\"";
  for (int j = 0; j < 6; ++j) s << " j" << (j + 1) << "=\"" << Num(q[j] * kDeg) << "\"";
  s << " />\n";
  return s.str();
}

}  // namespace

std::map<std::string, std::string> Val3Application(const Program& program, const std::string& arm,
                                                   const Val3Options& options) {
  std::string error;
  if (!options.IsValid(&error)) throw Error("VAL3 writer: " + error);
  const ArmProgram* ap = program.Find(arm);
  if (ap == nullptr) throw Error("VAL3 writer: the program has no arm \"" + arm + "\"");
  const std::string app = Val3ApplicationName(arm);
  if (!IsValidVal3ApplicationName(app)) {
    throw Error("VAL3 writer: arm \"" + arm + "\" gives no valid application name");
  }
  // The other arms, in program order: their counters come in on peer inputs 0, 1, ...
  std::vector<std::string> peers;
  for (const ArmProgram& other : program.arms) {
    if (other.name != arm) peers.push_back(other.name);
  }
  auto peer_index = [&](const std::string& name) {
    for (std::size_t k = 0; k < peers.size(); ++k) {
      if (peers[k] == name) return static_cast<int>(k);
    }
    throw Error("VAL3 writer: " + arm + " waits for unknown arm " + name);
  };

  std::ostringstream data;
  data << Header("Database", "Data/2") << "  <Datas>\n";
  data << "    <Data name=\"jHome\" access=\"private\" xsi:type=\"array\" type=\"jointRx\" "
          "size=\"1\">\n"
       << JointValue(0, ap->home) << "    </Data>\n";
  std::ostringstream code;
  code << "begin\n  // bodyspace plan for " << arm << " (cell " << program.cell << ", scene "
       << program.scene_sha256.substr(0, 12) << "), generated: do not edit.\n"
       << "  // Joints in degrees; the timing of the plan is in the sample spacing at mNom.\n"
       << "  call setStep(0)\n  doGripper = false\n"
       << "  movej(jHome[0], tGripper, mNom)\n  waitEndMove()\n";
  for (const ProgramStep& step : ap->steps) {
    code << "  // step " << step.index << ": " << StepTypeName(step.type) << ", planned "
         << Num(step.t_start) << " .. " << Num(step.t_end) << " s\n";
    switch (step.type) {
      case StepType::kMove: {
        const std::string name = "jS" + std::to_string(step.index);
        if (!IsValidVal3Name(name)) throw Error("VAL3 writer: invalid data name " + name);
        const int n = static_cast<int>(step.trajectory.q.size());
        data << "    <Data name=\"" << name
             << "\" access=\"private\" xsi:type=\"array\" type=\"jointRx\" size=\"" << n << "\">\n";
        for (int k = 0; k < n; ++k) data << JointValue(k, step.trajectory.q[k]);
        data << "    </Data>\n";
        // Sample 0 is where the arm stands.
        code << "  for l_i = 1 to " << n - 1 << "\n    movej(" << name
             << "[l_i], tGripper, mNom)\n  endFor\n";
        break;
      }
      case StepType::kGrasp:
        code << "  // grasp " << step.object << " at TCP (" << Num(step.tcp.x() * 1e3) << ", "
             << Num(step.tcp.y() * 1e3) << ", " << Num(step.tcp.z() * 1e3) << ") mm\n"
             << "  waitEndMove()\n  doGripper = true\n  delay(" << Num(step.Duration()) << ")\n";
        break;
      case StepType::kRelease:
        code << "  // release " << step.object << " into "
             << (step.hole ? *step.hole : std::string("the tray")) << " at TCP ("
             << Num(step.tcp.x() * 1e3) << ", " << Num(step.tcp.y() * 1e3) << ", "
             << Num(step.tcp.z() * 1e3) << ") mm\n"
             << "  waitEndMove()\n  doGripper = false\n  delay(" << Num(step.Duration()) << ")\n";
        break;
      case StepType::kWait:
        code << "  // wait until " << step.wait_arm << " has ended its step " << step.wait_step
             << "\n  call waitPeer(" << peer_index(step.wait_arm) << ", " << step.wait_step + 1
             << ")\n";
        break;
    }
    // The counter says "steps ended": only once the arm is still.
    code << "  waitEndMove()\n  call setStep(" << step.index + 1 << ")\n";
  }
  code << "end";

  data << "    <Data name=\"mNom\" access=\"private\" xsi:type=\"array\" type=\"mdesc\" "
          "size=\"1\">\n        <Value key=\"0\" accel=\""
       << Num(options.speed_percent) << "\" vel=\"" << Num(options.speed_percent) << "\" decel=\""
       << Num(options.speed_percent)
       << "\" tmax=\"99999\" rmax=\"99999\" blend=\"joint\" leave=\"1\" reach=\"1\" />\n"
          "    </Data>\n";
  data << "    <Data name=\"tGripper\" access=\"private\" xsi:type=\"array\" type=\"tool\" "
          "size=\"1\">\n        <Value key=\"0\" fatherId=\"flange[0]\" x=\"0\" y=\"0\" z=\"220\" "
          "rx=\"0\" ry=\"0\" rz=\"0\" ioLink=\"valve1\" />\n    </Data>\n";
  data << "    <Data name=\"doGripper\" access=\"private\" xsi:type=\"array\" type=\"dio\" "
          "size=\"1\">\n        <Value key=\"0\" link=\""
       << options.gripper_output << "\" />\n    </Data>\n";
  data << "    <Data name=\"doStep\" access=\"private\" xsi:type=\"array\" type=\"dio\" size=\""
       << options.counter_bits << "\">\n";
  for (int b = 0; b < options.counter_bits; ++b) {
    data << "        <Value key=\"" << b << "\" link=\"" << Subst(options.counter_output, b, 0)
         << "\" />\n";
  }
  data << "    </Data>\n";
  const int num_peers = std::max<int>(1, static_cast<int>(peers.size()));
  data << "    <Data name=\"diPeer\" access=\"private\" xsi:type=\"array\" type=\"dio\" size=\""
       << num_peers * options.counter_bits << "\">\n";
  for (int p = 0; p < num_peers; ++p) {
    for (int b = 0; b < options.counter_bits; ++b) {
      data << "        <Value key=\"" << p * options.counter_bits + b << "\" link=\""
           << Subst(options.peer_input, b, p) << "\" />\n";
    }
  }
  data << "    </Data>\n  </Datas>\n</Database>\n";

  std::map<std::string, std::string> files;
  files[app + ".dtx"] = data.str();
  files["start.pgx"] = ProgramFile(
      "start", "", "<Local name=\"l_i\" type=\"num\" xsi:type=\"array\" size=\"1\" />", code.str());
  files["stop.pgx"] = ProgramFile("stop", "", "", "begin\n  resetMotion()\nend");
  std::ostringstream set_step;
  set_step << "begin\n  // this arm's counter of ended steps, binary on doStep\n"
           << "  l_nRest = x_nStep\n  for l_i = 0 to " << options.counter_bits - 1 << "\n"
           << "    doStep[l_i] = (l_nRest - 2 * roundDown(l_nRest / 2)) == 1\n    l_nRest = "
              "roundDown(l_nRest / 2)\n"
           << "  endFor\nend";
  files["setStep.pgx"] = ProgramFile(
      "setStep", "<Parameter name=\"x_nStep\" type=\"num\" xsi:type=\"element\" use=\"value\" />",
      "<Local name=\"l_i\" type=\"num\" xsi:type=\"array\" size=\"1\" />"
      "<Local name=\"l_nRest\" type=\"num\" xsi:type=\"array\" size=\"1\" />",
      set_step.str());
  std::ostringstream wait_peer;
  wait_peer << "begin\n  // polls peer x_nPeer's counter until it is at least x_nStep\n"
            << "  do\n    l_nCount = 0\n    for l_i = " << options.counter_bits - 1
            << " to 0 step -1\n      l_nCount = l_nCount * 2\n"
            << "      if diPeer[x_nPeer * " << options.counter_bits << " + l_i] == true\n"
            << "        l_nCount = l_nCount + 1\n      endIf\n    endFor\n"
            << "    if l_nCount < x_nStep\n      delay(0.004)\n    endIf\n"
            << "  until l_nCount >= x_nStep\nend";
  files["waitPeer.pgx"] =
      ProgramFile("waitPeer",
                  "<Parameter name=\"x_nPeer\" type=\"num\" xsi:type=\"element\" use=\"value\" />"
                  "<Parameter name=\"x_nStep\" type=\"num\" xsi:type=\"element\" use=\"value\" />",
                  "<Local name=\"l_i\" type=\"num\" xsi:type=\"array\" size=\"1\" />"
                  "<Local name=\"l_nCount\" type=\"num\" xsi:type=\"array\" size=\"1\" />",
                  wait_peer.str());
  std::ostringstream project;
  project << "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
          << "<Project xmlns=\"http://www.staubli.com/robotics/VAL3/Project/3\">\n"
          << "  <Parameters version=\"s7.3\" stackSize=\"5000\" millimeterUnit=\"true\" />\n"
          << "  <Programs>\n";
  for (const char* p : {"setStep", "start", "stop", "waitPeer"}) {
    project << "    <Program file=\"" << p << ".pgx\" />\n";
  }
  project << "  </Programs>\n  <Database>\n    <Data file=\"" << app << ".dtx\" />\n"
          << "  </Database>\n  <Libraries />\n</Project>\n";
  files[app + ".pjx"] = project.str();
  return files;
}

std::vector<std::filesystem::path> WriteVal3Applications(const std::filesystem::path& dir,
                                                         const Program& program,
                                                         const Val3Options& options) {
  std::vector<std::filesystem::path> folders;
  for (const ArmProgram& arm : program.arms) {
    const std::filesystem::path folder = dir / Val3ApplicationName(arm.name);
    std::filesystem::create_directories(folder);
    for (const auto& [name, content] : Val3Application(program, arm.name, options)) {
      WriteFileAtomic(folder / name, content);
    }
    folders.push_back(folder);
  }
  return folders;
}

}  // namespace bodyspace::io
