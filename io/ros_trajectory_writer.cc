#include "io/ros_trajectory_writer.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <optional>
#include <sstream>

#include "io/atomic_file.h"
#include "io/error.h"

namespace bodyspace::io {
namespace {

std::vector<double> Velocities(const JointTrajectory& tr, std::size_t k) {
  std::vector<double> v(6, 0.0);
  const std::size_t n = tr.t.size();
  if (k == 0 || k + 1 >= n) return v;
  for (int j = 0; j < 6; ++j) {
    const double before = (tr.q[k][j] - tr.q[k - 1][j]) / (tr.t[k] - tr.t[k - 1]);
    const double after = (tr.q[k + 1][j] - tr.q[k][j]) / (tr.t[k + 1] - tr.t[k]);
    v[j] = 0.5 * (before + after);
  }
  return v;
}

// Where an arm stands at program time t (linear between samples, still between moves).
ProgramJoints StateAt(const ArmProgram& arm, double t) {
  ProgramJoints q = arm.home;
  for (const ProgramStep& s : arm.steps) {
    if (s.type != StepType::kMove) continue;
    if (t < s.t_start) break;
    const auto& tt = s.trajectory.t;
    if (t >= s.t_end) {
      q = s.trajectory.q.back();
      continue;
    }
    const std::size_t k = std::upper_bound(tt.begin(), tt.end(), t) - tt.begin();
    const std::size_t i = k == 0 ? 0 : k - 1;
    const double u = (t - tt[i]) / (tt[i + 1] - tt[i]);
    return s.trajectory.q[i] + u * (s.trajectory.q[i + 1] - s.trajectory.q[i]);
  }
  return q;
}

// ROS time: nanoseconds rounded, so a round trip is exact to 1 ns.
void EmitTime(YAML::Emitter& out, double t, RosVersion version) {
  const long long ns = std::llround(t * 1e9);
  const bool ros1 = version == RosVersion::kRos1;
  out << YAML::Flow << YAML::BeginMap << YAML::Key << (ros1 ? "secs" : "sec") << YAML::Value
      << ns / 1000000000LL << YAML::Key << (ros1 ? "nsecs" : "nanosec") << YAML::Value
      << ns % 1000000000LL << YAML::EndMap;
}

void EmitList(YAML::Emitter& out, const std::vector<double>& v) {
  out << YAML::Flow << YAML::BeginSeq;
  for (double x : v) out << x;
  out << YAML::EndSeq;
}

}  // namespace

std::vector<RosJointTrajectory> RosMoves(const Program& program, const std::string& arm) {
  const ArmProgram* ap = program.Find(arm);
  if (ap == nullptr) throw Error("ROS writer: the program has no arm \"" + arm + "\"");
  std::vector<RosJointTrajectory> out;
  for (const ProgramStep& s : ap->steps) {
    if (s.type != StepType::kMove) continue;
    RosJointTrajectory m;
    m.program_time = s.t_start;
    m.joint_names = ap->joint_names;
    for (std::size_t k = 0; k < s.trajectory.t.size(); ++k) {
      RosJointTrajectory::Point p;
      p.positions.assign(s.trajectory.q[k].data(), s.trajectory.q[k].data() + 6);
      p.velocities = Velocities(s.trajectory, k);
      p.time_from_start = s.trajectory.t[k] - s.t_start;
      m.points.push_back(std::move(p));
    }
    out.push_back(std::move(m));
  }
  return out;
}

RosJointTrajectory RosCombined(const Program& program) {
  RosJointTrajectory m;
  std::vector<double> times = {0.0};
  for (const ArmProgram& arm : program.arms) {
    for (const std::string& j : arm.joint_names) {
      m.joint_names.push_back(CombinedJointName(arm.name, j));
    }
    for (const ProgramStep& s : arm.steps) {
      times.push_back(s.t_start);
      times.push_back(s.t_end);
      if (s.type == StepType::kMove)
        times.insert(times.end(), s.trajectory.t.begin(), s.trajectory.t.end());
    }
  }
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end(),
                          [](double a, double b) { return std::abs(a - b) < 1e-9; }),
              times.end());
  std::vector<std::vector<double>> q(times.size());
  for (std::size_t k = 0; k < times.size(); ++k) {
    for (const ArmProgram& arm : program.arms) {
      const ProgramJoints x = StateAt(arm, times[k]);
      q[k].insert(q[k].end(), x.data(), x.data() + 6);
    }
  }
  for (std::size_t k = 0; k < times.size(); ++k) {
    RosJointTrajectory::Point p;
    p.positions = q[k];
    p.velocities.assign(q[k].size(), 0.0);
    if (k > 0 && k + 1 < times.size()) {
      for (std::size_t j = 0; j < q[k].size(); ++j) {
        p.velocities[j] = 0.5 * ((q[k][j] - q[k - 1][j]) / (times[k] - times[k - 1]) +
                                 (q[k + 1][j] - q[k][j]) / (times[k + 1] - times[k]));
      }
    }
    p.time_from_start = times[k];
    m.points.push_back(std::move(p));
  }
  return m;
}

const char* RosVersionName(RosVersion version) {
  return version == RosVersion::kRos1 ? "ros1" : "ros2";
}

std::string CombinedJointName(const std::string& arm, const std::string& joint) {
  return arm + "_" + joint;
}

std::string RosTrajectoryToYaml(const RosJointTrajectory& m, RosVersion version,
                                const std::string& comment) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::Comment("trajectory_msgs/JointTrajectory (" + std::string(RosVersionName(version)) +
                       "): " + comment);
  out << YAML::BeginMap << YAML::Key << "header" << YAML::Value << YAML::BeginMap;
  if (version == RosVersion::kRos1) out << YAML::Key << "seq" << YAML::Value << 0;
  out << YAML::Key << "stamp" << YAML::Value;
  EmitTime(out, 0.0, version);
  out << YAML::Key << "frame_id" << YAML::Value << YAML::DoubleQuoted << m.frame_id << YAML::EndMap;
  out << YAML::Key << "joint_names" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (const std::string& n : m.joint_names) out << YAML::DoubleQuoted << n;
  out << YAML::EndSeq;
  out << YAML::Key << "points" << YAML::Value << YAML::BeginSeq;
  for (const auto& p : m.points) {
    out << YAML::BeginMap << YAML::Key << "positions" << YAML::Value;
    EmitList(out, p.positions);
    out << YAML::Key << "velocities" << YAML::Value;
    EmitList(out, p.velocities);
    // The message's other per-point fields, empty as the controller expects them.
    out << YAML::Key << "accelerations" << YAML::Value << YAML::Flow << YAML::BeginSeq
        << YAML::EndSeq << YAML::Key << "effort" << YAML::Value << YAML::Flow << YAML::BeginSeq
        << YAML::EndSeq;
    out << YAML::Key << "time_from_start" << YAML::Value;
    EmitTime(out, p.time_from_start, version);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  if (!out.good()) throw Error("ROS writer: " + out.GetLastError());
  return std::string(out.c_str()) + "\n";
}

RosJointTrajectory RosTrajectoryFromYaml(const std::string& text, const std::string& source,
                                         RosVersion* version_out) {
  auto fail = [&](const std::string& where, const std::string& what) -> void {
    throw Error(source + ": " + where + ": " + what);
  };
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw Error(source + ": not YAML: " + e.what());
  }
  if (!root.IsMap()) fail("(top)", "expected a JointTrajectory mapping");
  for (const char* key : {"header", "joint_names", "points"}) {
    if (!root[key]) fail(key, "missing");
  }
  const YAML::Node stamp = root["header"]["stamp"];
  if (!stamp || !stamp.IsMap()) fail("header.stamp", "missing");
  const RosVersion version = stamp["secs"] ? RosVersion::kRos1 : RosVersion::kRos2;
  const bool ros1 = version == RosVersion::kRos1;
  auto time = [&](const YAML::Node& n, const std::string& where) {
    const char* s = ros1 ? "secs" : "sec";
    const char* ns = ros1 ? "nsecs" : "nanosec";
    if (!n.IsMap() || !n[s] || !n[ns]) {
      fail(where, std::string("expected {") + s + ", " + ns + "}");
    }
    long long a = 0, b = 0;
    try {
      a = n[s].as<long long>();
      b = n[ns].as<long long>();
    } catch (const YAML::Exception&) {
      fail(where, "not an integer time");
    }
    if (b < 0 || b >= 1000000000LL) fail(where, std::string(ns) + " must be in [0, 1e9)");
    return static_cast<double>(a) + static_cast<double>(b) * 1e-9;
  };
  auto numbers = [&](const YAML::Node& n, const std::string& where) {
    std::vector<double> out;
    if (!n || !n.IsSequence()) fail(where, "expected a list of numbers");
    for (std::size_t k = 0; k < n.size(); ++k) {
      double x = 0.0;
      try {
        x = n[k].as<double>();
      } catch (const YAML::Exception&) {
        fail(where + "[" + std::to_string(k) + "]", "not a number");
      }
      if (!std::isfinite(x)) fail(where + "[" + std::to_string(k) + "]", "not finite");
      out.push_back(x);
    }
    return out;
  };
  RosJointTrajectory m;
  if (time(stamp, "header.stamp") != 0.0) fail("header.stamp", "must be 0 (start at once)");
  if (root["header"]["frame_id"]) m.frame_id = root["header"]["frame_id"].as<std::string>();
  if (!root["joint_names"].IsSequence()) fail("joint_names", "expected a list");
  for (const auto& n : root["joint_names"]) m.joint_names.push_back(n.as<std::string>());
  if (!root["points"].IsSequence()) fail("points", "expected a list");
  for (std::size_t k = 0; k < root["points"].size(); ++k) {
    const YAML::Node p = root["points"][k];
    const std::string at = "points[" + std::to_string(k) + "]";
    RosJointTrajectory::Point point;
    point.positions = numbers(p["positions"], at + ".positions");
    point.velocities = numbers(p["velocities"], at + ".velocities");
    if (!p["time_from_start"]) fail(at + ".time_from_start", "missing");
    point.time_from_start = time(p["time_from_start"], at + ".time_from_start");
    if (point.positions.size() != m.joint_names.size() ||
        point.velocities.size() != m.joint_names.size()) {
      fail(at, std::to_string(point.positions.size()) + " positions and " +
                   std::to_string(point.velocities.size()) + " velocities for " +
                   std::to_string(m.joint_names.size()) + " joints");
    }
    if (k > 0 && !(point.time_from_start > m.points.back().time_from_start)) {
      fail(at + ".time_from_start", "not after the previous point's");
    }
    m.points.push_back(std::move(point));
  }
  if (version_out != nullptr) *version_out = version;
  return m;
}

std::string RosEventsToYaml(const Program& program, const std::string& arm) {
  const ArmProgram* ap = program.Find(arm);
  if (ap == nullptr) throw Error("ROS writer: the program has no arm \"" + arm + "\"");
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::Comment(arm +
                       "'s steps (s from the program's start): grasp / release drive the "
                       "gripper, wait and after follow the other arms' steps");
  out << YAML::BeginMap << YAML::Key << "arm" << YAML::Value << arm << YAML::Key << "events"
      << YAML::Value << YAML::BeginSeq;
  for (const ProgramStep& s : ap->steps) {
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "step" << YAML::Value << s.index
        << YAML::Key << "type" << YAML::Value << StepTypeName(s.type) << YAML::Key << "t_start"
        << YAML::Value << s.t_start << YAML::Key << "t_end" << YAML::Value << s.t_end;
    if (s.type == StepType::kGrasp || s.type == StepType::kRelease) {
      out << YAML::Key << "object" << YAML::Value << s.object;
    }
    if (s.type == StepType::kRelease) {
      out << YAML::Key << "hole" << YAML::Value;
      if (s.hole) {
        out << *s.hole;
      } else {
        out << YAML::Null;
      }
    }
    if (s.type == StepType::kWait) {
      out << YAML::Key << "wait_for" << YAML::Value << YAML::BeginMap << YAML::Key << "arm"
          << YAML::Value << s.wait_arm << YAML::Key << "step" << YAML::Value << s.wait_step
          << YAML::EndMap;
    }
    if (!s.after.empty()) {
      out << YAML::Key << "after" << YAML::Value << YAML::BeginSeq;
      for (const auto& g : s.after) {
        out << YAML::BeginMap << YAML::Key << "arm" << YAML::Value << g.arm << YAML::Key << "step"
            << YAML::Value << g.step << YAML::EndMap;
      }
      out << YAML::EndSeq;
    }
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  if (!out.good()) throw Error("ROS writer: " + out.GetLastError());
  return std::string(out.c_str()) + "\n";
}

std::vector<std::filesystem::path> WriteRosTrajectories(const std::filesystem::path& dir,
                                                        const Program& program) {
  std::vector<std::filesystem::path> files;
  auto write = [&](const std::filesystem::path& path, const std::string& text) {
    WriteFileAtomic(path, text);
    files.push_back(path);
  };
  for (const ArmProgram& arm : program.arms) {
    std::filesystem::create_directories(dir / arm.name);
    const auto moves = RosMoves(program, arm.name);
    std::size_t m = 0;
    for (const ProgramStep& s : arm.steps) {
      if (s.type != StepType::kMove) continue;
      const std::string stem = "step_" + std::to_string(s.index);
      std::ostringstream comment;
      comment << std::setprecision(10) << arm.name << " step " << s.index
              << " (move), begins at program time " << s.t_start << " s";
      write(dir / arm.name / (stem + ".yaml"),
            RosTrajectoryToYaml(moves[m], RosVersion::kRos2, comment.str()));
      write(dir / arm.name / (stem + ".ros1.yaml"),
            RosTrajectoryToYaml(moves[m], RosVersion::kRos1, comment.str()));
      ++m;
    }
    write(dir / arm.name / "events.yaml", RosEventsToYaml(program, arm.name));
  }
  std::filesystem::create_directories(dir);
  const RosJointTrajectory all = RosCombined(program);
  const std::string comment = "every arm (joints of cell.urdf), from the program's start";
  write(dir / "combined.yaml", RosTrajectoryToYaml(all, RosVersion::kRos2, comment));
  write(dir / "combined.ros1.yaml", RosTrajectoryToYaml(all, RosVersion::kRos1, comment));
  return files;
}

}  // namespace bodyspace::io
