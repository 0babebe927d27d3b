#pragma once

#include <Eigen/Core>
#include <istream>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace bodyspace::io {

// The cell simulator's verdict on a program, `report.json` in a "sim-report" artifact
// (hw/sim.h writes it, anything may read it back).
inline constexpr const char* kSimReportFormat = "bodyspace.sim-report/1";
inline constexpr const char* kSimReportFileName = "report.json";
inline constexpr const char* kSimReportKind = "sim-report";

// kOk: safe and correct. kUnsafe: something would collide or a joint would leave its limits.
// kIncorrect: safe, but the world does not come out as the program says (a grasp or release
// fails). kError: the program cannot run at all (deadlock, it does not fit the cell or scene).
enum class SimVerdict { kOk, kUnsafe, kIncorrect, kError };
const char* SimVerdictName(SimVerdict verdict);  // "ok", "unsafe", "incorrect", "error"

enum class ViolationKind {
  kJointLimit,         // a sample outside the URDF joint limits
  kJointSpeed,         // a joint faster than its rated speed (times the allowed fraction)
  kJointAcceleration,  // a joint accelerating harder than its limit
  kArmArm,             // two arms (links, gripper, held part) closer than the margin
  kArmTable,           // a link or the gripper closer to the table than the margin
  kArmObject,          // a link or the gripper closer to an object than the margin
  kPartObject,         // a held part closer to another object than the margin
  kPartTable,          // a held part pushed into the table
  kGrasp,              // a grasp that fails (nothing there, out of tolerance, hand full)
  kRelease,            // a release that fails (not held, off the hole, wrong depth, occupied)
  kDeadlock,           // a cycle of waits
  kMismatch,           // the program does not fit the cell or the scene
};
const char* ViolationKindName(ViolationKind kind);  // "arm-arm", "grasp", ...
// Which verdict a violation of this kind implies.
SimVerdict VerdictOf(ViolationKind kind);

// One violation; a geometric one is an episode: the pair stayed too close from `time` to
// `end_time`, closest at `worst_time`.
struct SimViolation {
  ViolationKind kind = ViolationKind::kArmArm;
  double time = 0.0;               // s, executed time of the first offending sample
  double end_time = 0.0;           // s, last offending sample
  double worst_time = 0.0;         // s, where `distance` was measured
  std::vector<std::string> arms;   // the arms involved (one or two)
  std::vector<std::string> links;  // per arm (or object) the capsule or item, same order as what
                                   // `message` names: "forearm", "gripper_palm", "part:fuse3",
                                   // "object:stand1", "table", "j2"
  std::optional<int> step;         // the step of arms[0] that was running, when known
  std::optional<double> distance;  // m, surface distance (negative: overlap), or the error
  std::optional<double> limit;     // m, the margin or tolerance that was broken
  std::string message;             // one line, names time, arms, links and numbers
  Eigen::Vector3d where = Eigen::Vector3d::Zero();  // world point to mark (m)
};

// One executed step of an arm.
struct SimStepRecord {
  int index = 0;
  std::string type;            // "move", "grasp", "release", "wait"
  double start = 0.0;          // s, as executed
  double end = 0.0;            // s
  double planned_start = 0.0;  // s, the program's t_start
  double planned_end = 0.0;    // s
  std::string label;           // "fuse3", "fuse3 -> stand1/h2", "tx90l#7"
  bool ok = true;              // false when the step caused a violation of its own
};

struct SimArmRecord {
  std::string name;
  double busy = 0.0;         // s moving, grasping or releasing
  double waiting = 0.0;      // s in waits
  double idle = 0.0;         // s before its first and after its last step, up to the makespan
  double path_length = 0.0;  // m travelled by the TCP
  std::vector<SimStepRecord> steps;
};

struct SimStandRecord {
  std::string stand;
  int holes = 0;
  int filled_before = 0;              // by the scene
  int filled_after = 0;               // at the end of the program
  std::vector<std::string> inserted;  // "fuse3 -> stand1/h2" in time order
  bool complete = false;              // every hole filled at the end
};

struct SimClearance {
  bool measured = false;  // false: no pair was ever evaluated (e.g. a one-arm cell)
  double distance = 0.0;  // m, surface distance
  double time = 0.0;      // s
  std::vector<std::string> arms;
  std::vector<std::string> links;
};

struct SimReport {
  SimVerdict verdict = SimVerdict::kError;
  std::string message;  // the first violation's message, or a one-line "ok" summary
  std::string cell;
  std::string scene_sha256;
  double makespan = 0.0;          // s as executed
  double planned_makespan = 0.0;  // s as the program's times say
  int assemblies_completed = 0;   // stands all of whose holes are filled at the end
  int parts_inserted = 0;
  std::vector<SimStandRecord> stands;
  SimClearance min_arm_clearance;     // between different arms
  SimClearance min_object_clearance;  // arms and held parts against objects and the table
  std::vector<SimArmRecord> arms;
  std::vector<SimViolation> violations;  // in time order
  std::vector<std::string> warnings;     // not failures (e.g. steps run earlier than planned)
  nlohmann::json options = nlohmann::json::object();  // the simulator's options
  int samples = 0;                                    // time samples evaluated
  double wall_time = 0.0;                             // s spent simulating
};

// Validated conversion: format tag, verdict and kinds known, finite numbers, times ordered.
// Errors name `source` and the field.
SimReport SimReportFromJson(const nlohmann::json& j, const std::string& source);
nlohmann::json SimReportToJson(const SimReport& report);
SimReport ReadSimReport(const std::string& path);
SimReport ReadSimReport(std::istream& in, const std::string& source);
void WriteSimReport(const std::string& path, const SimReport& report);  // atomic
void WriteSimReport(std::ostream& out, const SimReport& report);

}  // namespace bodyspace::io
