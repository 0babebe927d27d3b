#include "hw/replay.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "hw/geometry.h"
#include "hw/sim_schedule.h"
#include "io/error.h"
#include "io/stable_sort.h"

namespace bodyspace::hw {
namespace {

const char* const kArmColours[] = {"#1f77b4", "#ff7f0e", "#17becf", "#e377c2", "#8c564b"};

struct Placed {
  io::ReplaySegment segment;
  const std::string* name = nullptr;
};

// The closest approach between capsules of different arms, with the points on their surfaces.
std::optional<io::ReplayApproach> Closest(const std::vector<std::vector<Placed>>& placed) {
  std::optional<io::ReplayApproach> best;
  for (std::size_t i = 0; i < placed.size(); ++i) {
    for (std::size_t j = i + 1; j < placed.size(); ++j) {
      for (const Placed& ca : placed[i]) {
        for (const Placed& cb : placed[j]) {
          Eigen::Vector3d pa, pb;
          SegmentSegmentClosestPoints(ca.segment.a, ca.segment.b, cb.segment.a, cb.segment.b, &pa,
                                      &pb);
          const double axis = (pb - pa).norm();
          const double d = axis - ca.segment.radius - cb.segment.radius;
          if (best && d >= best->distance) continue;
          io::ReplayApproach r;
          r.distance = d;
          r.arm_a = static_cast<int>(i);
          r.arm_b = static_cast<int>(j);
          r.link_a = *ca.name;
          r.link_b = *cb.name;
          const Eigen::Vector3d u =
              axis > 1e-12 ? Eigen::Vector3d((pb - pa) / axis) : Eigen::Vector3d::UnitZ();
          r.point_a = pa + ca.segment.radius * u;
          r.point_b = pb - cb.segment.radius * u;
          best = r;
        }
      }
    }
  }
  return best;
}

io::ReplaySolid BoxSolid(const std::string& id, const std::string& role, const Eigen::Vector3d& min,
                         const Eigen::Vector3d& max) {
  io::ReplaySolid s;
  s.id = id;
  s.role = role;
  s.position = 0.5 * (min + max);
  s.size = max - min;
  return s;
}

double YawOf(const Eigen::Isometry3d& t) {
  const Eigen::Vector3d x = t.linear().col(0);
  return std::atan2(x.y(), x.x());
}

io::ReplaySolid PartAtRest(const WorldObject& o, double from) {
  io::ReplaySolid s;
  s.id = o.id;
  s.role = "part";
  s.cylinder = true;
  s.position = o.Bottom();
  s.size = Eigen::Vector3d(o.kind.diameter, o.kind.diameter, o.kind.height);
  s.t_from = from;
  return s;
}

}  // namespace

io::ReplayData SampleReplay(const std::vector<Arm>& arms, const Cell& cell, const io::Scene& scene,
                            const io::Program& program, const ReplayOptions& options) {
  if (!(options.rate > 0.0 && options.rate <= 1000.0))
    throw Error("replay: rate must be in (0, 1000] Hz");
  if (!(options.max_frame_bytes >= 1e3)) throw Error("replay: max_frame_bytes must be >= 1000");
  const int num_arms = static_cast<int>(arms.size());
  io::ReplayData data;
  data.title = options.title;
  data.source = options.source;
  data.notes = options.notes;
  data.violations = options.violations;
  const io::CellDescription& cd = cell.description();
  data.camera_position = cd.camera.world_from_camera.translation();
  data.camera_forward = cd.camera.world_from_camera.linear().col(2);

  std::vector<double> time_scale(program.arms.size(), 1.0);
  for (const auto& [name, factor] : options.arm_time_scale) {
    const int p = program.ArmIndex(name);
    if (p >= 0) time_scale[p] = factor;
  }
  const ExecutedSchedule schedule = ExecuteSchedule(program, time_scale);
  data.makespan = schedule.makespan;

  // Keyframes, world events and the steps' marks per arm.
  struct Event {
    double time = 0.0;
    int arm = 0, program_arm = 0, step = 0;
  };
  std::vector<JointTrack> tracks(num_arms);
  std::vector<Event> events;
  for (int a = 0; a < num_arms; ++a) {
    const Arm& arm = arms[a];
    io::ReplayArm ra;
    ra.name = arm.name();
    ra.colour = kArmColours[a % std::size(kArmColours)];
    ra.base = arm.world_from_base.translation();
    for (const LinkCapsule& c : arm.model.capsules()) {
      ra.capsule_names.push_back(c.name);
      ra.radii.push_back(c.radius);
    }
    data.arms.push_back(ra);
    const int p = program.ArmIndex(arm.name());
    if (p < 0) {
      tracks[a].Add(0.0, arm.home());
      continue;
    }
    tracks[a] = ExecutedTrack(program, schedule, p, time_scale[p]);
    const io::ArmProgram& ap = program.arms[p];
    const auto& executed = schedule.steps[p];
    for (std::size_t k = 0; k < executed.size(); ++k) {
      const io::ProgramStep& s = ap.steps[k];
      const ExecutedStep& ex = executed[k];
      if (s.type == io::StepType::kMove) continue;
      io::ReplayEvent e;
      e.arm = a;
      e.type = io::StepTypeName(s.type);
      e.start = ex.start;
      e.end = ex.end;
      if (s.type == io::StepType::kWait) {
        e.label = "waits for " + s.wait_arm + " step " + std::to_string(s.wait_step);
      } else {
        e.label = s.object;
        if (s.type == io::StepType::kRelease) e.label += " -> " + s.hole.value_or("tray");
        events.push_back({ex.start, a, p, static_cast<int>(k)});
      }
      data.events.push_back(e);
    }
  }
  io::StableSort(events.begin(), events.end(),
                 [](const Event& x, const Event& y) { return x.time < y.time; });

  // The simulator's grid (every keyframe and step boundary) plus the page's frame times.
  std::vector<double> grid = {0.0, schedule.makespan};
  for (const JointTrack& tr : tracks) grid.insert(grid.end(), tr.t.begin(), tr.t.end());
  for (const auto& arm_steps : schedule.steps) {
    for (const ExecutedStep& e : arm_steps) {
      grid.push_back(e.start);
      grid.push_back(e.end);
    }
  }
  // What one frame costs in the page's JSON: six numbers of about 9 characters per capsule (the
  // arms' and a held part each), the TCPs, the approach and the punctuation (measured: about
  // 1650 bytes for the mixed cell's 23 capsules).
  std::size_t capsules = 0;
  for (const Arm& arm : arms) capsules += arm.model.capsules().size() + 1;
  const double frame_bytes = 60.0 * static_cast<double>(capsules) + 30.0 * num_arms + 150.0;
  const double rate =
      std::max(std::min(options.rate, options.max_frame_bytes /
                                          (frame_bytes * std::max(schedule.makespan, 1e-3))),
               std::min(options.rate, 2.0));
  data.rate = rate;
  const int num_frames = static_cast<int>(std::ceil(schedule.makespan * rate - 1e-9)) + 1;
  std::vector<double> frame_times;
  for (int k = 0; k < num_frames; ++k) frame_times.push_back(std::min(k / rate, schedule.makespan));
  grid.insert(grid.end(), frame_times.begin(), frame_times.end());
  SortUniqueTimes(&grid);

  World world(scene, cell.catalogue(), cell.tray(), num_arms, options.world);
  // The fixed solids; parts at rest get a span per place they rest at.
  const io::TrayDescription& tray = cell.tray();
  data.solids.push_back(BoxSolid("tray", "tray",
                                 Eigen::Vector3d(tray.min_xy.x(), tray.min_xy.y(), -tray.thickness),
                                 Eigen::Vector3d(tray.max_xy.x(), tray.max_xy.y(), 0.0)));
  for (const io::KeepOutBox& k : cd.keep_out)
    data.solids.push_back(BoxSolid(k.name, "keep-out", k.min, k.max));
  std::vector<int> rest_span(world.objects().size(), -1);
  for (std::size_t i = 0; i < world.objects().size(); ++i) {
    const WorldObject& o = world.objects()[i];
    if (o.IsStand()) {
      io::ReplaySolid s;
      s.id = o.id;
      s.role = "stand";
      s.position = o.world_from_object * Eigen::Vector3d(0, 0, 0.5 * o.kind.height);
      s.size = Eigen::Vector3d(o.kind.length, o.kind.width, o.kind.height);
      s.yaw = YawOf(o.world_from_object);
      data.solids.push_back(s);
    } else {
      rest_span[i] = static_cast<int>(data.solids.size());
      data.solids.push_back(PartAtRest(o, 0.0));
    }
  }

  std::vector<std::string> held_names(num_arms);
  std::vector<std::vector<Placed>> placed(num_arms);
  std::vector<std::optional<io::ReplaySegment>> held(num_arms);
  std::vector<Eigen::Vector3d> tcp_now(num_arms, Eigen::Vector3d::Zero());
  RobotModel::Frames frames;
  std::size_t next_event = 0, next_frame = 0;
  for (const double t : grid) {
    while (next_event < events.size() && events[next_event].time <= t + kScheduleTimeEpsilon) {
      const Event& ev = events[next_event++];
      const io::ProgramStep& s = program.arms[ev.program_arm].steps[ev.step];
      const Arm& arm = arms[ev.arm];
      const Eigen::Isometry3d tcp(arm.world_from_base *
                                  arm.model.BaseFromTcp(tracks[ev.arm].At(ev.time)));
      const int object = world.FindObject(s.object);
      if (s.type == io::StepType::kGrasp) {
        if (world.Grasp(ev.arm, s.object, tcp).ok && object >= 0 && rest_span[object] >= 0) {
          data.solids[rest_span[object]].t_to = ev.time;
          rest_span[object] = -1;
        }
      } else if (world.Release(ev.arm, s.object, s.hole.value_or(""), tcp).ok && object >= 0) {
        rest_span[object] = static_cast<int>(data.solids.size());
        data.solids.push_back(PartAtRest(world.objects()[object], ev.time));
      }
    }
    for (int a = 0; a < num_arms; ++a) {
      const Arm& arm = arms[a];
      arm.model.ForwardKinematics(tracks[a].At(t), &frames);
      world.MoveHeld(a, arm.world_from_base * frames[RobotModel::kTcpFrame]);
      tcp_now[a] = arm.world_from_base * frames[RobotModel::kTcpFrame].translation();
      placed[a].clear();
      const auto& link_caps = arm.model.capsules();
      for (int c = 0; c < static_cast<int>(link_caps.size()); ++c) {
        const Capsule local = arm.model.CapsuleAt(c, frames);
        placed[a].push_back(
            {{arm.world_from_base * local.a, arm.world_from_base * local.b, local.radius},
             &link_caps[c].name});
      }
      held[a].reset();
      if (const int h = world.HeldBy(a); h >= 0) {
        const Capsule part = world.PartCapsule(h);
        held_names[a] = "part:" + world.objects()[h].id;
        held[a] = io::ReplaySegment{part.a, part.b, part.radius};
        placed[a].push_back({*held[a], &held_names[a]});
      }
    }
    const std::optional<io::ReplayApproach> approach = Closest(placed);
    if (approach && (!data.min_approach || approach->distance < data.min_approach->distance)) {
      data.min_approach = approach;
      data.min_approach->time = t;
    }
    if (next_frame < frame_times.size() && t >= frame_times[next_frame] - kScheduleTimeEpsilon) {
      while (next_frame < frame_times.size() &&
             t >= frame_times[next_frame] - kScheduleTimeEpsilon) {
        ++next_frame;
      }
      io::ReplayFrame f;
      f.time = t;
      for (int a = 0; a < num_arms; ++a) {
        std::vector<io::ReplaySegment> caps;
        for (std::size_t c = 0; c < arms[a].model.capsules().size(); ++c) {
          caps.push_back(placed[a][c].segment);
        }
        f.arms.push_back(std::move(caps));
      }
      f.held = held;
      f.tcp = tcp_now;
      f.approach = approach;
      if (f.approach) f.approach->time = t;
      data.frames.push_back(std::move(f));
    }
  }
  return data;
}

}  // namespace bodyspace::hw
