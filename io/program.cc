#include "io/program.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "io/atomic_file.h"
#include "io/error.h"
#include "io/json_fields.h"
#include "io/sha256.h"

namespace bodyspace::io {
using nlohmann::json;

namespace {

constexpr double kRadToDeg = 180.0 / M_PI;
// A joint step may exceed kMaxJointStep by rounding only (samples written as 1 deg exactly).
constexpr double kJointStepSlack = 1e-9;  // rad

std::string Num(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

std::string Deg(double rad) {
  std::ostringstream s;
  s.precision(4);
  s << rad * kRadToDeg << " deg";
  return s.str();
}

bool IsHex64(const std::string& s) {
  return s.size() == 64 && std::all_of(s.begin(), s.end(), [](char c) {
           return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
         });
}

// "<stand>/h<k>" with a non-empty stand id and k >= 1 (whether the stand exists is the
// simulator's question).
bool IsHoleName(const std::string& s) {
  const auto slash = s.rfind("/h");
  if (slash == std::string::npos || slash == 0 || slash + 2 >= s.size()) return false;
  if (s.find('/') != slash) return false;
  const std::string digits = s.substr(slash + 2);
  if (!std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    return false;
  }
  return digits[0] != '0';
}

std::optional<StepType> StepTypeFromName(const std::string& name) {
  for (StepType t : {StepType::kMove, StepType::kGrasp, StepType::kRelease, StepType::kWait}) {
    if (name == StepTypeName(t)) return t;
  }
  return std::nullopt;
}

// Throws Error("<source>: <where>: <what>").
[[noreturn]] void Fail(const std::string& source, const std::string& where,
                       const std::string& what) {
  throw Error(source + ": " + where + ": " + what);
}

ProgramJoints JointsFromJson(const json& v, const std::string& source, const std::string& where) {
  if (!v.is_array() || v.size() != static_cast<std::size_t>(kProgramJointCount)) {
    Fail(source, where, "expected " + std::to_string(kProgramJointCount) + " joint angles (rad)");
  }
  ProgramJoints q;
  for (int i = 0; i < kProgramJointCount; ++i) {
    if (!v[i].is_number()) Fail(source, where, "element " + std::to_string(i) + " is not a number");
    q[i] = v[i].get<double>();
    if (!std::isfinite(q[i]))
      Fail(source, where, "element " + std::to_string(i) + " is not finite");
  }
  return q;
}

// Fields each step type has besides index, type, t_start and t_end.
const std::vector<std::string>& OwnFields(StepType type) {
  static const std::vector<std::string> kMove = {"trajectory"};
  static const std::vector<std::string> kGrasp = {"object", "tcp"};
  static const std::vector<std::string> kRelease = {"object", "hole", "tcp"};
  static const std::vector<std::string> kWait = {"for"};
  switch (type) {
    case StepType::kMove:
      return kMove;
    case StepType::kGrasp:
      return kGrasp;
    case StepType::kRelease:
      return kRelease;
    case StepType::kWait:
      return kWait;
  }
  return kMove;
}

ProgramStep StepFromJson(const JsonFields& f, const std::string& source) {
  ProgramStep step;
  step.index = f.Int("index");
  const std::string type_name = f.String("type");
  const auto type = StepTypeFromName(type_name);
  if (!type) {
    f.Fail("type",
           "unknown step type \"" + type_name + "\" (expected move, grasp, release or wait)");
  }
  step.type = *type;
  step.t_start = f.Number("t_start");
  step.t_end = f.Number("t_end");
  // A field of another type is a mistake (e.g. a move that names an object), not an extension.
  const auto& own = OwnFields(step.type);
  if (f.Has("after")) {
    for (const JsonFields& g : f.Array("after")) {
      step.after.push_back({g.String("arm"), g.Int("step")});
    }
  }
  for (const char* key : {"trajectory", "object", "hole", "tcp", "for"}) {
    const bool belongs = std::find(own.begin(), own.end(), key) != own.end();
    if (!belongs && f.Has(key)) {
      f.Fail(key, "a " + type_name + " step has no \"" + std::string(key) + "\"");
    }
  }
  switch (step.type) {
    case StepType::kMove: {
      const JsonFields traj = f.Child("trajectory");
      const Eigen::VectorXd t = traj.Vector("t", -1);
      step.trajectory.t.assign(t.data(), t.data() + t.size());
      if (!traj.Has("q") || !traj.raw().at("q").is_array()) {
        traj.Fail("q", "expected an array of joint samples");
      }
      const json& q = traj.raw().at("q");
      step.trajectory.q.reserve(q.size());
      for (std::size_t k = 0; k < q.size(); ++k) {
        step.trajectory.q.push_back(
            JointsFromJson(q[k], source, traj.path() + ".q[" + std::to_string(k) + "]"));
      }
      break;
    }
    case StepType::kGrasp:
    case StepType::kRelease: {
      step.object = f.String("object");
      const Eigen::VectorXd tcp = f.Vector("tcp", 3);
      step.tcp = tcp;
      if (step.type == StepType::kRelease) {
        if (!f.Has("hole")) f.Fail("hole", "missing (null when the part is put down on the tray)");
        const json& hole = f.raw().at("hole");
        if (hole.is_null()) {
          step.hole.reset();
        } else if (hole.is_string()) {
          step.hole = hole.get<std::string>();
        } else {
          f.Fail("hole", "expected a hole name or null");
        }
      }
      break;
    }
    case StepType::kWait: {
      const JsonFields w = f.Child("for");
      step.wait_arm = w.String("arm");
      step.wait_step = w.Int("step");
      break;
    }
  }
  return step;
}

void ValidateArm(const Program& program, int a, const std::string& source) {
  const ArmProgram& arm = program.arms[a];
  const std::string where = "arms[" + std::to_string(a) + "]";
  if (arm.name.empty()) Fail(source, where + ".name", "must not be empty");
  if (arm.joint_names.size() != static_cast<std::size_t>(kProgramJointCount)) {
    Fail(source, where + ".joint_names",
         "expected " + std::to_string(kProgramJointCount) + " names, got " +
             std::to_string(arm.joint_names.size()));
  }
  std::set<std::string> names;
  for (const auto& n : arm.joint_names) {
    if (n.empty()) Fail(source, where + ".joint_names", "a joint name is empty");
    if (!names.insert(n).second) Fail(source, where + ".joint_names", "\"" + n + "\" listed twice");
  }
  if (!arm.home.allFinite()) Fail(source, where + ".home", "not finite");

  ProgramJoints current = arm.home;  // where the arm stands
  for (std::size_t i = 0; i < arm.steps.size(); ++i) {
    const ProgramStep& s = arm.steps[i];
    const std::string at = where + ".steps[" + std::to_string(i) + "]";
    if (s.index != static_cast<int>(i)) {
      Fail(source, at + ".index",
           "is " + std::to_string(s.index) + ", expected " + std::to_string(i) +
               " (steps are numbered 0, 1, ... in order)");
    }
    if (!std::isfinite(s.t_start) || !std::isfinite(s.t_end)) {
      Fail(source, at, "t_start and t_end must be finite");
    }
    if (s.t_start < 0.0)
      Fail(source, at + ".t_start", Num(s.t_start) + " s is before the start (0)");
    if (s.t_end < s.t_start) {
      Fail(source, at + ".t_end", Num(s.t_end) + " s is before t_start " + Num(s.t_start) + " s");
    }
    // An interlocked step may start later: the arm stands still until its interlocks allow.
    const double gap = i > 0 ? s.t_start - arm.steps[i - 1].t_end : 0.0;
    if (i > 0 &&
        (gap < -kProgramTimeTolerance || (gap > kProgramTimeTolerance && s.after.empty()))) {
      Fail(source, at + ".t_start",
           Num(s.t_start) + " s, but the previous step ends at " + Num(arm.steps[i - 1].t_end) +
               " s (an arm's steps are contiguous, unless a step waits for its interlocks)");
    }
    switch (s.type) {
      case StepType::kMove: {
        const JointTrajectory& tr = s.trajectory;
        const std::string tw = at + ".trajectory";
        if (!(s.t_end > s.t_start))
          Fail(source, at + ".t_end", "a move must take time (t_end > t_start)");
        if (tr.t.size() < 2) Fail(source, tw + ".t", "a move needs at least two samples");
        if (tr.q.size() != tr.t.size()) {
          Fail(source, tw + ".q",
               std::to_string(tr.q.size()) + " samples for " + std::to_string(tr.t.size()) +
                   " times");
        }
        if (std::abs(tr.t.front() - s.t_start) > kProgramTimeTolerance) {
          Fail(source, tw + ".t[0]",
               Num(tr.t.front()) + " s, but the step starts at " + Num(s.t_start) + " s");
        }
        if (std::abs(tr.t.back() - s.t_end) > kProgramTimeTolerance) {
          Fail(source, tw + ".t[" + std::to_string(tr.t.size() - 1) + "]",
               Num(tr.t.back()) + " s, but the step ends at " + Num(s.t_end) + " s");
        }
        for (std::size_t k = 0; k < tr.t.size(); ++k) {
          if (!std::isfinite(tr.t[k]))
            Fail(source, tw + ".t[" + std::to_string(k) + "]", "not finite");
          if (!tr.q[k].allFinite())
            Fail(source, tw + ".q[" + std::to_string(k) + "]", "not finite");
          if (k > 0 && !(tr.t[k] > tr.t[k - 1])) {
            Fail(source, tw + ".t[" + std::to_string(k) + "]",
                 Num(tr.t[k]) + " s does not come after the previous sample's " + Num(tr.t[k - 1]) +
                     " s (times must increase strictly)");
          }
        }
        for (int j = 0; j < kProgramJointCount; ++j) {
          if (std::abs(tr.q[0][j] - current[j]) > kProgramJointTolerance) {
            Fail(source, tw + ".q[0]",
                 "starts with " + arm.joint_names[j] + " = " + Num(tr.q[0][j]) +
                     " rad, but the arm stands at " + Num(current[j]) +
                     " rad (a move starts where the arm is: home or the previous move's end; the "
                     "arm is still during grasp, release and wait)");
          }
        }
        for (std::size_t k = 1; k < tr.q.size(); ++k) {
          for (int j = 0; j < kProgramJointCount; ++j) {
            const double step = std::abs(tr.q[k][j] - tr.q[k - 1][j]);
            if (step > kMaxJointStep + kJointStepSlack) {
              Fail(source, tw + ".q[" + std::to_string(k) + "]",
                   "joint " + arm.joint_names[j] + " moves " + Deg(step) +
                       " since the previous sample (at most " + Deg(kMaxJointStep) +
                       "; insert samples)");
            }
          }
        }
        current = tr.q.back();
        break;
      }
      case StepType::kGrasp:
      case StepType::kRelease:
        if (s.object.empty()) Fail(source, at + ".object", "must name a part of the scene");
        if (!s.tcp.allFinite()) Fail(source, at + ".tcp", "not finite");
        if (s.tcp.cwiseAbs().maxCoeff() > 10.0) {
          Fail(source, at + ".tcp", "more than 10 m from the origin (units must be metres)");
        }
        if (s.type == StepType::kRelease && s.hole && !IsHoleName(*s.hole)) {
          Fail(source, at + ".hole",
               "\"" + *s.hole +
                   "\" is not a hole name \"<stand>/h<k>\" (null: put down on the tray)");
        }
        break;
      case StepType::kWait: {
        const int other = program.ArmIndex(s.wait_arm);
        if (other < 0) {
          Fail(source, at + ".for.arm", "\"" + s.wait_arm + "\" is not an arm of the program");
        }
        if (other == a) Fail(source, at + ".for.arm", "an arm cannot wait for itself");
        const int n = static_cast<int>(program.arms[other].steps.size());
        if (s.wait_step < 0 || s.wait_step >= n) {
          Fail(source, at + ".for.step",
               std::to_string(s.wait_step) + " is not a step of " + s.wait_arm + " (it has " +
                   std::to_string(n) + ")");
        }
        break;
      }
    }
    std::set<std::string> guarded;
    for (std::size_t g = 0; g < s.after.size(); ++g) {
      const std::string gat = at + ".after[" + std::to_string(g) + "]";
      const int other = program.ArmIndex(s.after[g].arm);
      if (other < 0) {
        Fail(source, gat + ".arm", "\"" + s.after[g].arm + "\" is not an arm of the program");
      }
      if (other == a) Fail(source, gat + ".arm", "a step cannot wait for its own arm");
      if (!guarded.insert(s.after[g].arm).second) {
        Fail(source, gat + ".arm", "a second interlock on " + s.after[g].arm + " (keep the later)");
      }
      const int n = static_cast<int>(program.arms[other].steps.size());
      if (s.after[g].step < 0 || s.after[g].step >= n) {
        Fail(source, gat + ".step",
             std::to_string(s.after[g].step) + " is not a step of " + s.after[g].arm + " (it has " +
                 std::to_string(n) + ")");
      }
    }
  }
}

json JointsToJson(const ProgramJoints& q) {
  json a = json::array();
  for (int i = 0; i < kProgramJointCount; ++i) a.push_back(q[i]);
  return a;
}

}  // namespace

const char* StepTypeName(StepType type) {
  switch (type) {
    case StepType::kMove:
      return "move";
    case StepType::kGrasp:
      return "grasp";
    case StepType::kRelease:
      return "release";
    case StepType::kWait:
      return "wait";
  }
  return "unknown";
}

ProgramJoints ArmProgram::ConfigurationAfter(int index) const {
  ProgramJoints q = home;
  for (int i = 0; i <= index && i < static_cast<int>(steps.size()); ++i) {
    if (steps[i].type == StepType::kMove && !steps[i].trajectory.q.empty()) {
      q = steps[i].trajectory.q.back();
    }
  }
  return q;
}

const ArmProgram* Program::Find(const std::string& arm) const {
  const int i = ArmIndex(arm);
  return i < 0 ? nullptr : &arms[i];
}

int Program::ArmIndex(const std::string& arm) const {
  for (std::size_t i = 0; i < arms.size(); ++i) {
    if (arms[i].name == arm) return static_cast<int>(i);
  }
  return -1;
}

double Program::Makespan() const {
  double m = 0.0;
  for (const auto& a : arms) m = std::max(m, a.EndTime());
  return m;
}

std::string SceneDigest(const Scene& scene) { return Sha256Hex(SceneToJson(scene).dump()); }

void ValidateProgram(const Program& program, const std::string& source) {
  if (program.cell.empty()) Fail(source, "cell", "must name the cell");
  if (!IsHex64(program.scene_sha256)) {
    Fail(source, "scene_sha256", "expected 64 lower-case hex digits (io::SceneDigest)");
  }
  if (program.arms.empty()) Fail(source, "arms", "a program needs at least one arm");
  std::set<std::string> names;
  for (std::size_t a = 0; a < program.arms.size(); ++a) {
    if (!names.insert(program.arms[a].name).second) {
      Fail(source, "arms[" + std::to_string(a) + "].name",
           "arm \"" + program.arms[a].name + "\" appears twice");
    }
  }
  for (std::size_t a = 0; a < program.arms.size(); ++a) {
    ValidateArm(program, static_cast<int>(a), source);
  }
}

Program ProgramFromJson(const json& j, const std::string& source) {
  JsonFields f(j, source);
  f.RequireFormat(kProgramFormat);
  Program program;
  program.cell = f.String("cell");
  program.scene_sha256 = f.String("scene_sha256");
  for (const JsonFields& af : f.Array("arms")) {
    ArmProgram arm;
    arm.name = af.String("name");
    arm.joint_names = af.Strings("joint_names");
    if (!af.Has("home")) af.Fail("home", "missing");
    arm.home = JointsFromJson(af.raw().at("home"), source, af.path() + ".home");
    for (const JsonFields& sf : af.Array("steps")) arm.steps.push_back(StepFromJson(sf, source));
    program.arms.push_back(std::move(arm));
  }
  ValidateProgram(program, source);
  return program;
}

json ProgramToJson(const Program& program) {
  json j;
  j["format"] = kProgramFormat;
  j["cell"] = program.cell;
  j["scene_sha256"] = program.scene_sha256;
  j["arms"] = json::array();
  for (const ArmProgram& arm : program.arms) {
    json ja;
    ja["name"] = arm.name;
    ja["joint_names"] = arm.joint_names;
    ja["home"] = JointsToJson(arm.home);
    ja["steps"] = json::array();
    for (const ProgramStep& s : arm.steps) {
      json js;
      js["index"] = s.index;
      js["type"] = StepTypeName(s.type);
      js["t_start"] = s.t_start;
      js["t_end"] = s.t_end;
      switch (s.type) {
        case StepType::kMove: {
          json q = json::array();
          for (const auto& qk : s.trajectory.q) q.push_back(JointsToJson(qk));
          js["trajectory"] = {{"t", s.trajectory.t}, {"q", q}};
          break;
        }
        case StepType::kGrasp:
        case StepType::kRelease:
          js["object"] = s.object;
          js["tcp"] = {s.tcp.x(), s.tcp.y(), s.tcp.z()};
          if (s.type == StepType::kRelease) js["hole"] = s.hole ? json(*s.hole) : json(nullptr);
          break;
        case StepType::kWait:
          js["for"] = {{"arm", s.wait_arm}, {"step", s.wait_step}};
          break;
      }
      // Omitted when empty: programs without interlocks keep their text (and digests).
      if (!s.after.empty()) {
        json guards = json::array();
        for (const ProgramStep::Guard& g : s.after) {
          guards.push_back({{"arm", g.arm}, {"step", g.step}});
        }
        js["after"] = guards;
      }
      ja["steps"].push_back(js);
    }
    j["arms"].push_back(ja);
  }
  return j;
}

Program ReadProgram(std::istream& in, const std::string& source) {
  std::ostringstream s;
  s << in.rdbuf();
  return ProgramFromJson(ParseJson(s.str(), source), source);
}

Program ReadProgram(const std::string& path) { return ProgramFromJson(ReadJsonFile(path), path); }

namespace {

// Readable JSON without one number per line: steps one per line, trajectories one sample per
// line. Every value goes through nlohmann's dump, so numbers round-trip exactly.
void WriteProgramText(std::ostream& out, const Program& program) {
  const json j = ProgramToJson(program);
  out << "{\n  \"format\": " << j["format"].dump() << ",\n  \"cell\": " << j["cell"].dump()
      << ",\n  \"scene_sha256\": " << j["scene_sha256"].dump() << ",\n  \"arms\": [";
  for (std::size_t a = 0; a < j["arms"].size(); ++a) {
    const json& ja = j["arms"][a];
    out << (a ? ",\n" : "\n") << "    {\"name\": " << ja["name"].dump()
        << ", \"joint_names\": " << ja["joint_names"].dump()
        << ",\n     \"home\": " << ja["home"].dump() << ",\n     \"steps\": [";
    for (std::size_t i = 0; i < ja["steps"].size(); ++i) {
      const json& js = ja["steps"][i];
      out << (i ? ",\n" : "\n") << "      {\"index\": " << js["index"].dump()
          << ", \"type\": " << js["type"].dump() << ", \"t_start\": " << js["t_start"].dump()
          << ", \"t_end\": " << js["t_end"].dump();
      for (const char* key : {"object", "hole", "tcp", "for", "after"}) {
        if (js.contains(key)) out << ", \"" << key << "\": " << js[key].dump();
      }
      if (js.contains("trajectory")) {
        const json& tr = js["trajectory"];
        out << ",\n       \"trajectory\": {\"t\": " << tr["t"].dump() << ",\n        \"q\": [";
        for (std::size_t k = 0; k < tr["q"].size(); ++k) {
          out << (k ? ",\n          " : "") << tr["q"][k].dump();
        }
        out << "]}";
      }
      out << "}";
    }
    out << (ja["steps"].empty() ? "]}" : "\n     ]}");
  }
  out << "\n  ]\n}\n";
}

}  // namespace

void WriteProgram(std::ostream& out, const Program& program) {
  ValidateProgram(program, "program to write");
  WriteProgramText(out, program);
}

void WriteProgram(const std::string& path, const Program& program) {
  ValidateProgram(program, path);
  WriteFileAtomic(path, [&](std::ostream& out) { WriteProgramText(out, program); });
}

}  // namespace bodyspace::io
