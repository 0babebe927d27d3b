// The simulator's options and what its summary says: hw/sim.h's value types, apart from the
// simulation itself (hw/sim.cc).

#include <cmath>
#include <sstream>

#include "hw/sim.h"
#include "hw/sim_internal.h"

namespace bodyspace::hw {

using sim_internal::Fixed;
using sim_internal::Mm;
using sim_internal::Secs;

bool SimOptions::IsValid(std::string* error) const {
  auto check = [&](double v, double lo, double hi, const char* name, const char* unit) {
    if (v >= lo && v <= hi) return true;
    if (error != nullptr) {
      std::ostringstream s;
      s << name << " = " << v << (*unit ? " " : "") << unit << ": must be in [" << lo << ", " << hi
        << "]";
      *error = s.str();
    }
    return false;
  };
  if (!(speed_limit_fraction > 0.0)) {
    if (error != nullptr) *error = "speed_limit_fraction must be in (0, 1]";
    return false;
  }
  if (!(max_joint_step > 0.0)) {
    if (error != nullptr) *error = "max_joint_step must be in (0, 1 deg]";
    return false;
  }
  for (const auto& [id, margin] : object_margins) {
    if (!(margin >= 0.0 && margin <= 0.5)) {
      if (error != nullptr) {
        *error =
            "object_margins[" + id + "] = " + std::to_string(margin) + ": must be in [0, 0.5] m";
      }
      return false;
    }
  }
  for (const auto& [arm, factor] : arm_time_scale) {
    if (!(factor >= 0.1 && factor <= 10.0)) {
      if (error != nullptr) {
        *error =
            "arm_time_scale[" + arm + "] = " + std::to_string(factor) + ": must be in [0.1, 10]";
      }
      return false;
    }
  }
  return check(arm_arm_margin, 0.0, 0.5, "arm_arm_margin", "m") &&
         check(arm_object_margin, 0.0, 0.5, "arm_object_margin", "m") &&
         check(arm_table_margin, 0.0, 0.5, "arm_table_margin", "m") &&
         check(part_object_margin, 0.0, 0.5, "part_object_margin", "m") &&
         check(speed_limit_fraction, 0.0, 1.0, "speed_limit_fraction", "") &&
         check(max_joint_step, 0.0, M_PI / 180.0, "max_joint_step", "rad") &&
         check(stated_tcp_tolerance, 0.0, 1.0, "stated_tcp_tolerance", "m") &&
         check(timing_tolerance, 0.0, 10.0, "timing_tolerance", "s") &&
         check(min_gripper_time, 0.0, 10.0, "min_gripper_time", "s") && world.IsValid(error);
}

nlohmann::json SimOptions::ToJson() const {
  nlohmann::json j = {{"arm_arm_margin", arm_arm_margin},
                      {"arm_object_margin", arm_object_margin},
                      {"arm_table_margin", arm_table_margin},
                      {"part_object_margin", part_object_margin},
                      {"object_margins", object_margins},
                      {"speed_limit_fraction", speed_limit_fraction},
                      {"check_acceleration", check_acceleration},
                      {"max_joint_step", max_joint_step},
                      {"check_scene_digest", check_scene_digest},
                      {"stated_tcp_tolerance", stated_tcp_tolerance},
                      {"timing_tolerance", timing_tolerance},
                      {"min_gripper_time", min_gripper_time},
                      {"grasp_position_tolerance", world.grasp_position_tolerance},
                      {"grasp_axis_tolerance", world.grasp_axis_tolerance},
                      {"insertion_tolerance", world.insertion_tolerance},
                      {"release_height_tolerance", world.release_height_tolerance},
                      {"release_axis_tolerance", world.release_axis_tolerance},
                      {"put_down_clearance", world.put_down_clearance},
                      {"contact_tolerance", world.contact_tolerance},
                      {"centring_fingers", world.centring_fingers},
                      {"grasp_margins", world.grasp_margins},
                      {"insertion_margins", world.insertion_margins}};
  // Only when set: reports of planned-speed runs keep their form.
  if (!arm_time_scale.empty()) j["arm_time_scale"] = arm_time_scale;
  return j;
}

const char* SimStatusName(SimStatus status) {
  switch (status) {
    case SimStatus::kOk:
      return "ok";
    case SimStatus::kUnsafe:
      return "unsafe";
    case SimStatus::kIncorrect:
      return "incorrect";
    case SimStatus::kDeadlock:
      return "deadlock";
    case SimStatus::kMismatch:
      return "mismatch";
    case SimStatus::kInvalidOptions:
      return "invalid options";
  }
  return "unknown";
}

const io::SimViolation* SimulationSummary::FirstViolation() const {
  return report.violations.empty() ? nullptr : &report.violations.front();
}

std::string SimulationSummary::BriefReport() const {
  std::ostringstream s;
  s << "sim: " << SimStatusName(status);
  if (status == SimStatus::kInvalidOptions || status == SimStatus::kMismatch) {
    s << ": " << message;
    return s.str();
  }
  s << ", makespan " << Secs(report.makespan) << ", " << report.parts_inserted
    << " parts inserted, " << report.assemblies_completed << " assemblies complete";
  if (report.min_arm_clearance.measured) {
    s << ", min arm clearance " << Mm(report.min_arm_clearance.distance);
  }
  if (!report.violations.empty()) {
    s << ", " << report.violations.size() << " violation"
      << (report.violations.size() > 1 ? "s" : "") << "; first: " << message;
  }
  s << " (" << report.samples << " samples, " << Fixed(wall_time * 1000.0, 1) << " ms)";
  return s.str();
}

std::string SimulationSummary::FullReport() const {
  std::ostringstream s;
  s << "Cell simulation\n"
    << "  status                 " << SimStatusName(status) << "\n"
    << "  verdict                " << io::SimVerdictName(report.verdict) << "\n"
    << "  message                " << message << "\n"
    << "  makespan               " << Secs(report.makespan) << " (planned "
    << Secs(report.planned_makespan) << ")\n"
    << "  parts inserted         " << report.parts_inserted << "\n"
    << "  assemblies complete    " << report.assemblies_completed << "\n";
  for (const auto& st : report.stands) {
    s << "    " << st.stand << ": " << st.filled_after << " / " << st.holes << " holes filled ("
      << st.filled_before << " before)" << (st.complete ? ", complete" : "") << "\n";
  }
  auto clearance = [&](const char* what, const io::SimClearance& c) {
    s << "  " << what;
    if (!c.measured) {
      s << "not measured\n";
      return;
    }
    s << Mm(c.distance) << " at " << Secs(c.time) << " (";
    for (std::size_t i = 0; i < c.arms.size(); ++i) {
      s << (i ? ", " : "") << c.arms[i] << (i < c.links.size() ? " " + c.links[i] : "");
    }
    for (std::size_t i = c.arms.size(); i < c.links.size(); ++i) s << ", " << c.links[i];
    s << ")\n";
  };
  clearance("min arm clearance      ", report.min_arm_clearance);
  clearance("min object clearance   ", report.min_object_clearance);
  for (const auto& a : report.arms) {
    s << "  arm " << a.name << ": busy " << Secs(a.busy) << ", waiting " << Secs(a.waiting)
      << ", idle " << Secs(a.idle) << ", " << a.steps.size() << " steps, TCP path "
      << Fixed(a.path_length, 3) << " m\n";
  }
  s << "  violations             " << report.violations.size() << "\n";
  for (const auto& v : report.violations)
    s << "    [" << io::ViolationKindName(v.kind) << "] " << v.message << "\n";
  s << "  warnings               " << report.warnings.size() << "\n";
  for (const auto& w : report.warnings) s << "    " << w << "\n";
  s << "  samples                " << report.samples << " (" << distance_queries
    << " distance queries)\n"
    << "  wall time              " << Fixed(wall_time * 1000.0, 2) << " ms\n";
  return s.str();
}

}  // namespace bodyspace::hw
