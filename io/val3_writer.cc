#include "io/val3_writer.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "io/atomic_file.h"
#include "io/error.h"

namespace bodyspace::io {

bool Val3Options::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (counter_bits < 1 || counter_bits > 31) return fail("counter_bits: must be in [1, 31]");
  if (!(speed_percent > 0.0 && speed_percent <= 100.0)) {
    return fail("speed_percent: must be in (0, 100]");
  }
  if (!(home_tolerance > 0.0 && home_tolerance <= 0.2)) {
    return fail("home_tolerance: must be in (0, 0.2] rad");
  }
  for (const auto& [arm, a] : arms) {
    if (!a.tool.xyz.allFinite() || !a.tool.rxyz.allFinite() || a.tool.xyz.norm() > 2.0) {
      return fail("arms." + arm + ".tool: finite and within 2 m of the flange (units: m, rad)");
    }
  }
  return true;
}

Eigen::Vector3d Val3Angles(const Eigen::Matrix3d& r) {
  // R = Rx Ry Rz: R(0,2) = sin ry, R(1,2) = -sin rx cos ry, R(0,1) = -cos ry sin rz.
  const double ry = std::asin(std::clamp(r(0, 2), -1.0, 1.0));
  return Eigen::Vector3d(std::atan2(-r(1, 2), r(2, 2)), ry, std::atan2(-r(0, 1), r(0, 0)));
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
  s << std::setprecision(10) << (std::abs(v) < 1e-12 ? 0.0 : v);
  return s.str();
}

// Text inside a VAL3 string literal (no quotes; the pendant shows it as it is).
std::string Literal(const std::string& text) {
  std::string out;
  for (char c : text) out += c == '"' ? '\'' : c;
  return out;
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

std::string Local(const std::string& name, const std::string& type, int size = 1) {
  return "<Local name=\"" + name + "\" type=\"" + type + "\" xsi:type=\"array\" size=\"" +
         std::to_string(size) + "\" />";
}
std::string Param(const std::string& name, const std::string& type, bool reference = false) {
  return "<Parameter name=\"" + name + "\" type=\"" + type + "\" xsi:type=\"element\" use=\"" +
         (reference ? "reference" : "value") + "\" />";
}

std::string JointValue(int key, const ProgramJoints& q) {
  std::ostringstream s;
  s << "        <Value key=\"" << key << "\"";
  for (int j = 0; j < 6; ++j) s << " j" << (j + 1) << "=\"" << Num(q[j] * kDeg) << "\"";
  s << " />\n";
  return s.str();
}

// x y z rx ry rz attributes in mm and degrees.
std::string PoseAttributes(const Val3Pose& p) {
  std::ostringstream s;
  s << "x=\"" << Num(p.xyz.x() * 1e3) << "\" y=\"" << Num(p.xyz.y() * 1e3) << "\" z=\""
    << Num(p.xyz.z() * 1e3) << "\" rx=\"" << Num(p.rxyz.x() * kDeg) << "\" ry=\""
    << Num(p.rxyz.y() * kDeg) << "\" rz=\"" << Num(p.rxyz.z() * kDeg) << "\"";
  return s.str();
}

std::string Mdesc(const std::string& name, double percent, const char* blend, double mm) {
  std::ostringstream s;
  s << "    <Data name=\"" << name
    << "\" access=\"private\" xsi:type=\"array\" type=\"mdesc\" size=\"1\">\n"
    << "        <Value key=\"0\" accel=\"" << Num(percent) << "\" vel=\"" << Num(percent)
    << "\" decel=\"" << Num(percent) << "\" tmax=\"99999\" rmax=\"99999\" blend=\"" << blend
    << "\" leave=\"" << Num(mm) << "\" reach=\"" << Num(mm) << "\" />\n    </Data>\n";
  return s.str();
}

std::string Dio(const std::string& name, const std::vector<std::string>& links) {
  std::ostringstream s;
  s << "    <Data name=\"" << name
    << "\" access=\"private\" xsi:type=\"array\" type=\"dio\" size=\"" << links.size() << "\">\n";
  for (std::size_t k = 0; k < links.size(); ++k) {
    s << "        <Value key=\"" << k << "\" link=\"" << links[k] << "\" />\n";
  }
  s << "    </Data>\n";
  return s.str();
}

// "call fail(...)" and leave start(): the application ends, stop() clears the counter.
std::string Stop(const std::string& indent, const std::string& message) {
  return indent + "call fail(\"" + Literal(message) + "\")\n" + indent + "return\n";
}

}  // namespace

std::map<std::string, std::string> Val3Application(const Program& program, const std::string& arm,
                                                   const Val3Options& options) {
  std::string error;
  if (!options.IsValid(&error)) throw Error("VAL3 writer: " + error);
  const ArmProgram* ap = program.Find(arm);
  if (ap == nullptr) throw Error("VAL3 writer: the program has no arm \"" + arm + "\"");
  const auto arm_options = options.arms.find(arm);
  if (arm_options == options.arms.end()) {
    throw Error("VAL3 writer: no tool for arm \"" + arm +
                "\" (hw::Val3OptionsFor takes it from the arm's description)");
  }
  const Val3Arm& va = arm_options->second;
  const std::string app = Val3ApplicationName(arm);
  if (!IsValidVal3ApplicationName(app)) {
    throw Error("VAL3 writer: arm \"" + arm + "\" gives no valid application name");
  }
  const int bits = options.counter_bits;
  std::vector<std::string> arms_of_program;
  for (const ArmProgram& a : program.arms) arms_of_program.push_back(a.name);
  const ControllerIo io = va.io ? *va.io : DefaultControllerIo(arms_of_program, arm, bits);
  if (!CheckControllerIo(io, arms_of_program, arm, bits, &error)) {
    throw Error("VAL3 writer: controller I/O of " + error);
  }
  // The other arms, in program order: their counters come in on peer block 0, 1, ...
  std::vector<const ArmProgram*> peers;
  for (const ArmProgram& other : program.arms) {
    if (other.name != arm) peers.push_back(&other);
  }
  auto peer_index = [&](const std::string& name) {
    for (std::size_t k = 0; k < peers.size(); ++k) {
      if (peers[k]->name == name) return static_cast<int>(k);
    }
    throw Error("VAL3 writer: " + arm + " waits for unknown arm " + name);
  };
  for (const auto& [index, pose] : va.linear_moves) {
    if (index < 0 || index >= static_cast<int>(ap->steps.size()) ||
        ap->steps[index].type != StepType::kMove) {
      throw Error("VAL3 writer: " + arm + ": linear move " + std::to_string(index) +
                  " is not a move step");
    }
  }
  // The tool's open / close times: the longest gripper step, so no grasp is cut short.
  double gripper_time = 0.0;
  for (const ProgramStep& step : ap->steps) {
    if (step.type == StepType::kGrasp || step.type == StepType::kRelease) {
      gripper_time = std::max(gripper_time, step.Duration());
    }
  }

  std::ostringstream data;
  data << Header("Database", "Data/2") << "  <Datas>\n";
  data << "    <Data name=\"jHome\" access=\"private\" xsi:type=\"array\" type=\"jointRx\" "
          "size=\"1\">\n"
       << JointValue(0, ap->home) << "    </Data>\n";
  std::ostringstream code;
  const std::string tol = Num(options.home_tolerance * kDeg);
  code << "begin\n  // bodyspace plan for " << arm << " (cell " << program.cell << ", scene "
       << program.scene_sha256.substr(0, 12) << "), generated: do not edit, re-deploy.\n"
       << "  // mm and degrees. The plan's timing is not relied on: every step that could meet\n"
       << "  // another arm's waits for it (waitPeer), whatever the speeds.\n"
       << "  // ---- start-up checks\n"
       << "  if esStatus() != 0\n"
       << Stop("    ", app + ": emergency stop engaged or not acknowledged")
       << "  endIf\n  if isPowered() == false\n"
       << Stop("    ", app + ": arm power is off: enable it, then start again") << "  endIf\n"
       << "  l_jNow = herej()\n  if abs(l_jNow.j1 - jHome[0].j1) > " << tol
       << " or abs(l_jNow.j2 - jHome[0].j2) > " << tol << " or abs(l_jNow.j3 - jHome[0].j3) > "
       << tol << " or abs(l_jNow.j4 - jHome[0].j4) > " << tol
       << " or abs(l_jNow.j5 - jHome[0].j5) > " << tol << " or abs(l_jNow.j6 - jHome[0].j6) > "
       << tol << "\n"
       << Stop("    ", app + ": the arm is not at its home (jHome, " + tol +
                           " deg per joint): jog it there first")
       << "  endIf\n  if diPartPresent == true\n"
       << Stop("    ", app + ": a part is in the gripper: remove it first") << "  endIf\n"
       << "  call setStep(0)\n  for l_i = 0 to " << bits - 1 << "\n    if doStep[l_i] == true\n"
       << Stop("      ", app + ": a step output stays on after its reset: check doStep's wiring")
       << "    endIf\n  endFor\n";
  for (std::size_t k = 0; k < peers.size(); ++k) {
    const int n = static_cast<int>(peers[k]->steps.size());
    code << "  call readPeer(" << k << ", l_nPeer)\n  if l_nPeer > " << n << "\n"
         << Stop("    ", app + ": " + peers[k]->name + "'s step counter reads more than its " +
                             std::to_string(n) +
                             " steps: it runs another plan, or diPeer's wiring is wrong")
         << "  endIf\n";
  }
  code << "  open(tGripper)\n  // ---- the plan\n";
  for (const ProgramStep& step : ap->steps) {
    code << "  // step " << step.index << ": " << StepTypeName(step.type) << ", planned "
         << Num(step.t_start) << " .. " << Num(step.t_end) << " s\n";
    for (const ProgramStep::Guard& g : step.after) {
      code << "  // interlock: not before " << g.arm << " has ended its step " << g.step << "\n"
           << "  call waitPeer(" << peer_index(g.arm) << ", " << g.step + 1 << ")\n";
    }
    switch (step.type) {
      case StepType::kMove: {
        const auto linear = va.linear_moves.find(step.index);
        if (linear != va.linear_moves.end()) {
          const std::string name = "pS" + std::to_string(step.index);
          if (!IsValidVal3Name(name)) throw Error("VAL3 writer: invalid data name " + name);
          data << "    <Data name=\"" << name
               << "\" access=\"private\" xsi:type=\"array\" type=\"pointRx\" size=\"1\">\n"
               << "        <Value key=\"0\" fatherId=\"world[0]\" "
               << PoseAttributes(linear->second)
               << " shoulder=\"ssame\" elbow=\"esame\" wrist=\"wsame\" />\n    </Data>\n";
          code << "  movel(" << name << "[0], tGripper, mLine)\n";
          break;
        }
        const std::string name = "jS" + std::to_string(step.index);
        if (!IsValidVal3Name(name)) throw Error("VAL3 writer: invalid data name " + name);
        const int n = static_cast<int>(step.trajectory.q.size());
        data << "    <Data name=\"" << name
             << "\" access=\"private\" xsi:type=\"array\" type=\"jointRx\" size=\"" << n << "\">\n";
        for (int k = 0; k < n; ++k) data << JointValue(k, step.trajectory.q[k]);
        data << "    </Data>\n";
        // Sample 0 is where the arm stands; the inner samples blend, the last is reached.
        if (n > 2) {
          code << "  for l_i = 1 to " << n - 2 << "\n    movej(" << name
               << "[l_i], tGripper, mBlend)\n  endFor\n";
        }
        code << "  movej(" << name << "[" << n - 1 << "], tGripper, mStop)\n";
        break;
      }
      case StepType::kGrasp:
        code << "  // grasp " << step.object << " at TCP (" << Num(step.tcp.x() * 1e3) << ", "
             << Num(step.tcp.y() * 1e3) << ", " << Num(step.tcp.z() * 1e3)
             << ") mm (world)\n  close(tGripper)\n  if diPartPresent == false\n"
             << Stop("    ", app + " step " + std::to_string(step.index) + ": no " + step.object +
                                 " in the gripper after the grasp")
             << "  endIf\n";
        break;
      case StepType::kRelease:
        code << "  // release " << step.object << " into "
             << (step.hole ? *step.hole : std::string("the tray")) << " at TCP ("
             << Num(step.tcp.x() * 1e3) << ", " << Num(step.tcp.y() * 1e3) << ", "
             << Num(step.tcp.z() * 1e3) << ") mm (world)\n  open(tGripper)\n"
             << "  if diPartPresent == true\n"
             << Stop("    ", app + " step " + std::to_string(step.index) + ": " + step.object +
                                 " still in the gripper after the release")
             << "  endIf\n";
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

  data << Mdesc("mBlend", options.speed_percent, "joint", 1.0)
       << Mdesc("mStop", options.speed_percent, "off", 0.0)
       << Mdesc("mLine", options.speed_percent, "off", 0.0);
  data << "    <Data name=\"tGripper\" access=\"private\" xsi:type=\"array\" type=\"tool\" "
          "size=\"1\">\n        <Value key=\"0\" fatherId=\"flange[0]\" "
       << PoseAttributes(va.tool) << " ioLink=\"" << io.gripper_output << "\" open=\""
       << Num(gripper_time) << "\" close=\"" << Num(gripper_time) << "\" />\n    </Data>\n";
  data << Dio("diPartPresent", {io.part_present_input});
  std::vector<std::string> step_links, peer_links;
  for (int b = 0; b < bits; ++b) step_links.push_back(BlockLink(io.step_outputs, b, true));
  data << Dio("doStep", step_links);
  for (const ArmProgram* peer : peers) {
    for (int b = 0; b < bits; ++b) {
      peer_links.push_back(BlockLink(io.peer_inputs.at(peer->name), b, false));
    }
  }
  // A single-arm program still declares the array its programs name.
  if (peer_links.empty()) peer_links = {io.part_present_input};
  data << Dio("diPeer", peer_links);
  data << "  </Datas>\n</Database>\n";

  std::map<std::string, std::string> files;
  files[app + ".dtx"] = data.str();
  files["start.pgx"] = ProgramFile(
      "start", "", Local("l_i", "num") + Local("l_nPeer", "num") + Local("l_jNow", "jointRx"),
      code.str());
  // A held part stays held: the gripper is left as it is.
  files["stop.pgx"] = ProgramFile("stop", "", "",
                                  "begin\n  resetMotion()\n  // peers must not read this "
                                  "run's count at their next start\n  call setStep(0)\nend");
  std::ostringstream set_step;
  set_step << "begin\n  // this arm's count of ended steps, Gray coded on doStep: one output "
              "changes per step;\n  // written from the highest output down, so that a reset "
              "only lowers the count\n"
           << "  l_nRest = x_nStep\n  for l_i = 0 to " << bits - 1 << "\n"
           << "    l_bBin[l_i] = (l_nRest - 2 * roundDown(l_nRest / 2)) == 1\n"
           << "    l_nRest = roundDown(l_nRest / 2)\n  endFor\n"
           << "  doStep[" << bits - 1 << "] = l_bBin[" << bits - 1 << "]\n"
           << "  for l_i = " << bits - 2 << " to 0 step -1\n"
           << "    doStep[l_i] = l_bBin[l_i] != l_bBin[l_i + 1]\n  endFor\nend";
  files["setStep.pgx"] =
      ProgramFile("setStep", Param("x_nStep", "num"),
                  Local("l_i", "num") + Local("l_nRest", "num") + Local("l_bBin", "bool", bits),
                  set_step.str());
  std::ostringstream read_peer;
  read_peer << "begin\n  // peer x_nPeer's Gray-coded count, read until two passes agree. The "
               "inputs are\n"
            << "  // taken from the lowest up: a reset, written from the highest output down, is\n"
            << "  // then seen as one of its own steps, each a lower count\n"
            << "  x_nCount = -1\n  do\n    l_nLast = x_nCount\n"
            << "    for l_i = 0 to " << bits - 1 << "\n      l_bIn[l_i] = diPeer[x_nPeer * " << bits
            << " + l_i] == true\n    endFor\n"
            << "    x_nCount = 0\n    l_bBin = false\n    for l_i = " << bits - 1
            << " to 0 step -1\n      l_bBin = l_bBin != l_bIn[l_i]\n"
            << "      x_nCount = x_nCount * 2\n      if l_bBin == true\n"
            << "        x_nCount = x_nCount + 1\n      endIf\n    endFor\n"
            << "  until x_nCount == l_nLast\nend";
  files["readPeer.pgx"] =
      ProgramFile("readPeer", Param("x_nPeer", "num") + Param("x_nCount", "num", true),
                  Local("l_i", "num") + Local("l_nLast", "num") + Local("l_bBin", "bool") +
                      Local("l_bIn", "bool", bits),
                  read_peer.str());
  files["waitPeer.pgx"] = ProgramFile(
      "waitPeer", Param("x_nPeer", "num") + Param("x_nStep", "num"), Local("l_nCount", "num"),
      "begin\n  // until peer x_nPeer has ended x_nStep steps\n  call readPeer(x_nPeer, "
      "l_nCount)\n  while l_nCount < x_nStep\n    delay(0.004)\n    call readPeer(x_nPeer, "
      "l_nCount)\n  endWhile\nend");
  files["fail.pgx"] = ProgramFile(
      "fail", Param("x_sMsg", "string"), "",
      "begin\n  // why the program stops, on the pendant and in the log\n  resetMotion()\n"
      "  popUpMsg(x_sMsg)\n  logMsg(x_sMsg)\nend");
  std::ostringstream project;
  project << "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
          << "<Project xmlns=\"http://www.staubli.com/robotics/VAL3/Project/3\">\n"
          << "  <Parameters version=\"s7.3\" stackSize=\"5000\" millimeterUnit=\"true\" />\n"
          << "  <Programs>\n";
  for (const char* p : {"fail", "readPeer", "setStep", "start", "stop", "waitPeer"}) {
    project << "    <Program file=\"" << p << ".pgx\" />\n";
  }
  project << "  </Programs>\n  <Database>\n    <Data file=\"" << app << ".dtx\" />\n"
          << "  </Database>\n  <Libraries />\n</Project>\n";
  files[app + ".pjx"] = project.str();
  return files;
}

std::vector<std::filesystem::path> WriteVal3Applications(const std::filesystem::path& dir,
                                                         const Program& program,
                                                         const Val3Options& options,
                                                         const std::vector<std::string>& only) {
  std::vector<std::filesystem::path> folders;
  for (const ArmProgram& arm : program.arms) {
    if (!only.empty() && std::find(only.begin(), only.end(), arm.name) == only.end()) continue;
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
