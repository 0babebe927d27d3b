#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace bodyspace::io {

// replay.html: one self-contained page that plays a program of every arm in 3D (three.js,
// inlined from the build; io/three_js.h) with a timeline, play/pause, a speed choice, the
// steps' events as marks and the closest approach between arms. It loads nothing: the data
// is embedded as JSON between kReplayDataBegin and kReplayDataEnd. The writer takes plain
// data; hw/replay.h samples it from a program and a cell. SI units, world frame, z up.
inline constexpr const char* kReplayFormat = "bodyspace.replay/1";
inline constexpr const char* kReplayDataBegin =
    "<script type=\"application/json\" id=\"bodyspace-replay\">";
inline constexpr const char* kReplayDataEnd = "</script>";

// A segment with a radius: an arm link's collision capsule, or a held part.
struct ReplaySegment {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double radius = 0.0;  // m
};

struct ReplayArm {
  std::string name;
  std::string colour;                      // CSS colour, e.g. "#1f77b4"
  std::vector<std::string> capsule_names;  // one per capsule of every frame
  std::vector<double> radii;               // m, one per capsule
  Eigen::Vector3d base = Eigen::Vector3d::Zero();
};

// A fixed solid: the tray, a stand, a keep-out region (boxes), or a part at rest (a cylinder
// standing on its base) while it is not held.
struct ReplaySolid {
  std::string id;
  std::string role;  // "tray", "stand", "keep-out", "part"
  bool cylinder = false;
  // Boxes: the centre; cylinders: the centre of the base.
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  // Boxes: extents along their own x, y, z; cylinders: (diameter, diameter, height).
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  double yaw = 0.0;  // rad about z
  // Shown from t_from until t_to (s); a part is at rest between a release and the next grasp.
  double t_from = 0.0;
  double t_to = 1e300;
};

// The closest pair of points between two different arms at one time.
struct ReplayApproach {
  double distance = 0.0;  // m, surface distance (negative: overlapping)
  double time = 0.0;      // s
  int arm_a = 0, arm_b = 1;
  std::string link_a, link_b;
  Eigen::Vector3d point_a = Eigen::Vector3d::Zero();  // on arm_a's surface (world)
  Eigen::Vector3d point_b = Eigen::Vector3d::Zero();
};

struct ReplayFrame {
  double time = 0.0;                               // s
  std::vector<std::vector<ReplaySegment>> arms;    // per arm: its capsules, ReplayArm's order
  std::vector<std::optional<ReplaySegment>> held;  // per arm: the part it holds
  std::optional<ReplayApproach> approach;          // none with fewer than two arms
  std::vector<Eigen::Vector3d> tcp;                // per arm: its TCP (world, m)
};

struct ReplayEvent {
  int arm = 0;
  std::string type;               // "grasp", "release", "wait"
  double start = 0.0, end = 0.0;  // s
  std::string label;              // "fuse3", "fuse3 -> stand1/h2", "waits for tx90l step 7"
};

// Where and when the simulator found a program unsafe or wrong, marked on the timeline and in
// the view.
struct ReplayViolation {
  double start = 0.0, end = 0.0;                    // s
  Eigen::Vector3d where = Eigen::Vector3d::Zero();  // world point (m)
  std::string message;                              // the simulator's one line
};

struct ReplayData {
  std::string title;
  std::string source;     // what wrote the page: "plan", "sim"
  double makespan = 0.0;  // s
  double rate = 20.0;     // frames per second of the sampling
  std::vector<ReplayArm> arms;
  std::vector<ReplayFrame> frames;  // in time order, from 0 to the makespan
  std::vector<ReplaySolid> solids;
  std::vector<ReplayEvent> events;
  // The smallest arm-arm distance over the whole program (sampled more finely than the frames).
  std::optional<ReplayApproach> min_approach;
  Eigen::Vector3d camera_position = Eigen::Vector3d::Zero();
  Eigen::Vector3d camera_forward = Eigen::Vector3d::UnitZ();
  std::vector<std::string> notes;  // shown above the view, e.g. the simulator's verdict
  std::vector<ReplayViolation> violations;
};

// The embedded JSON: lengths rounded to 0.1 mm and times to 1 ms to keep pages small.
nlohmann::json ReplayToJson(const ReplayData& data);
// The whole page.
std::string ReplayPageHtml(const ReplayData& data);
// Writes the page atomically.
void WriteReplayPage(const std::filesystem::path& path, const ReplayData& data);
// The JSON embedded in a page's text (what tests and tools read back); throws Error when the
// markers are missing or the JSON does not parse.
nlohmann::json ReplayJsonFromPage(const std::string& html);

}  // namespace bodyspace::io
