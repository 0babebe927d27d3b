#include "io/ros_trajectory_writer.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <optional>
#include <regex>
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

std::string Num(double v) {
  std::ostringstream s;
  s << std::setprecision(17) << v;
  return s.str();
}

std::string List(const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t k = 0; k < v.size(); ++k) s += (k ? ", " : "") + Num(v[k]);
  return s + "]";
}

// ROS time as {secs, nsecs}; nanoseconds are rounded, so a round trip is exact to 1 ns.
std::string Time(double t) {
  long long ns = std::llround(t * 1e9);
  return "{secs: " + std::to_string(ns / 1000000000LL) +
         ", nsecs: " + std::to_string(ns % 1000000000LL) + "}";
}

}  // namespace

std::vector<RosJointTrajectory> RosMoves(const Program& program, const std::string& arm) {
  const ArmProgram* ap = program.Find(arm);
  if (ap == nullptr) throw Error("ROS writer: the program has no arm \"" + arm + "\"");
  std::vector<RosJointTrajectory> out;
  for (const ProgramStep& s : ap->steps) {
    if (s.type != StepType::kMove) continue;
    RosJointTrajectory m;
    m.stamp = s.t_start;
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
    for (const std::string& j : arm.joint_names) m.joint_names.push_back(arm.name + "/" + j);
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

std::string RosTrajectoryToYaml(const RosJointTrajectory& m, const std::string& comment) {
  std::ostringstream s;
  s << "# trajectory_msgs/JointTrajectory: " << comment << "\n";
  s << "header:\n  frame_id: \"" << m.frame_id << "\"\n  stamp: " << Time(m.stamp) << "\n";
  s << "joint_names: [";
  for (std::size_t k = 0; k < m.joint_names.size(); ++k) {
    s << (k ? ", " : "") << "\"" << m.joint_names[k] << "\"";
  }
  s << "]\npoints:\n";
  for (const auto& p : m.points) {
    s << "  - positions: " << List(p.positions) << "\n    velocities: " << List(p.velocities)
      << "\n    time_from_start: " << Time(p.time_from_start) << "\n";
  }
  return s.str();
}

RosJointTrajectory RosTrajectoryFromYaml(const std::string& text, const std::string& source) {
  RosJointTrajectory m;
  std::istringstream in(text);
  std::string line;
  int number = 0;
  const std::regex time_re(R"(\{secs: (-?\d+), nsecs: (\d+)\})");
  auto fail = [&](const std::string& what) {
    throw Error(source + ":" + std::to_string(number) + ": " + what);
  };
  auto parse_time = [&](const std::string& v) {
    std::smatch t;
    if (!std::regex_match(v, t, time_re)) fail("expected {secs: S, nsecs: N}, got " + v);
    return std::stoll(t[1]) + std::stoll(t[2]) * 1e-9;
  };
  auto parse_list = [&](const std::string& v) {
    if (v.size() < 2 || v.front() != '[' || v.back() != ']') fail("expected a [list]");
    std::vector<double> out;
    std::stringstream items(v.substr(1, v.size() - 2));
    std::string item;
    while (std::getline(items, item, ',')) {
      std::size_t used = 0;
      double x = 0;
      try {
        x = std::stod(item, &used);
      } catch (const std::exception&) {
        fail("not a number: " + item);
      }
      if (!std::isfinite(x)) fail("not a finite number: " + item);
      out.push_back(x);
    }
    return out;
  };
  auto value_of = [&](const std::string& l, const std::string& key) -> std::optional<std::string> {
    const std::size_t p = l.find(key + ": ");
    if (p == std::string::npos) return std::nullopt;
    return l.substr(p + key.size() + 2);
  };
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line[0] == '#' || line == "header:" || line == "points:") continue;
    if (auto v = value_of(line, "frame_id")) {
      if (v->size() < 2) fail("frame_id");
      m.frame_id = v->substr(1, v->size() - 2);
    } else if (auto v = value_of(line, "stamp")) {
      m.stamp = parse_time(*v);
    } else if (auto v = value_of(line, "joint_names")) {
      std::string list = *v;
      if (list.size() < 2) fail("joint_names");
      std::stringstream items(list.substr(1, list.size() - 2));
      std::string item;
      while (std::getline(items, item, ',')) {
        const std::size_t a = item.find('"'), b = item.rfind('"');
        if (a == std::string::npos || b <= a) fail("joint name not quoted: " + item);
        m.joint_names.push_back(item.substr(a + 1, b - a - 1));
      }
    } else if (auto v = value_of(line, "- positions")) {
      m.points.emplace_back();
      m.points.back().positions = parse_list(*v);
    } else if (auto v = value_of(line, "velocities")) {
      if (m.points.empty()) fail("velocities before positions");
      m.points.back().velocities = parse_list(*v);
    } else if (auto v = value_of(line, "time_from_start")) {
      if (m.points.empty()) fail("time_from_start before positions");
      m.points.back().time_from_start = parse_time(*v);
    } else {
      fail("unexpected line: " + line);
    }
  }
  for (std::size_t k = 0; k < m.points.size(); ++k) {
    const auto& p = m.points[k];
    if (p.positions.size() != m.joint_names.size() || p.velocities.size() != m.joint_names.size()) {
      throw Error(source + ": points[" + std::to_string(k) +
                  "]: " + std::to_string(p.positions.size()) + " positions for " +
                  std::to_string(m.joint_names.size()) + " joints");
    }
    if (k > 0 && !(p.time_from_start > m.points[k - 1].time_from_start)) {
      throw Error(source + ": points[" + std::to_string(k) + "]: time_from_start not increasing");
    }
  }
  return m;
}

std::vector<std::filesystem::path> WriteRosTrajectories(const std::filesystem::path& dir,
                                                        const Program& program) {
  std::vector<std::filesystem::path> files;
  for (const ArmProgram& arm : program.arms) {
    std::filesystem::create_directories(dir / arm.name);
    const auto moves = RosMoves(program, arm.name);
    std::size_t m = 0;
    for (const ProgramStep& s : arm.steps) {
      if (s.type != StepType::kMove) continue;
      const auto path = dir / arm.name / ("step_" + std::to_string(s.index) + ".yaml");
      WriteFileAtomic(
          path, RosTrajectoryToYaml(moves[m++], arm.name + " step " + std::to_string(s.index) +
                                                    " (move), stamp = program time"));
      files.push_back(path);
    }
  }
  std::filesystem::create_directories(dir);
  const auto path = dir / "combined.yaml";
  WriteFileAtomic(
      path, RosTrajectoryToYaml(RosCombined(program), "every arm, time_from_start = program time"));
  files.push_back(path);
  return files;
}

}  // namespace bodyspace::io
