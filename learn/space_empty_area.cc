#include "learn/space_empty_area.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <tuple>

namespace bodyspace::learn {

const char* ToString(EmptyAreaStatus status) {
  switch (status) {
    case EmptyAreaStatus::kNotRun:
      return "not run";
    case EmptyAreaStatus::kFound:
      return "found";
    case EmptyAreaStatus::kNoCandidate:
      return "no candidate";
    case EmptyAreaStatus::kInvalidOptions:
      return "invalid options";
  }
  return "unknown";
}

bool EmptyAreaOptions::IsValid(std::string* error) const {
  if (!activity.IsValid(error)) {
    if (error != nullptr) *error = "activity." + *error;
    return false;
  }
  std::ostringstream s;
  if (!(gripper_width > 0.0 && std::isfinite(gripper_width))) {
    s << "gripper_width = " << gripper_width << ": must be a positive length (m)";
  } else if (!(clearance >= 0.0 && std::isfinite(clearance))) {
    s << "clearance = " << clearance << ": must be >= 0 m";
  } else {
    return true;
  }
  if (error != nullptr) *error = s.str();
  return false;
}

std::string EmptyArea::BriefReport() const {
  char buf[256];
  if (!found()) {
    std::snprintf(buf, sizeof(buf), "empty area: %s: %s", ToString(status), message.c_str());
  } else {
    std::snprintf(buf, sizeof(buf),
                  "empty area: neuron %d at (%.3f, %.3f, %.3f) m, activity %.3g, gap %.1f mm "
                  "(%d of %d candidates admissible)",
                  neuron, position.x(), position.y(), position.z(), activity, 1e3 * gap, admissible,
                  candidates);
  }
  return buf;
}

EmptyArea FindEmptyArea(const SpaceMap& map, const std::vector<int>& candidates,
                        const std::vector<ObjectFootprint>& objects,
                        const EmptyAreaOptions& options) {
  EmptyArea result;
  std::string error;
  if (!options.IsValid(&error)) {
    result.status = EmptyAreaStatus::kInvalidOptions;
    result.message = error;
    return result;
  }
  const ActivityField field(options.activity);
  result.candidates = static_cast<int>(candidates.size());
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // (activity within T, total activity, -gap, index): smaller is better.
  std::tuple<double, double, double, int> best{kInf, kInf, kInf, -1};
  for (int i : candidates) {
    const Eigen::Vector3d s = map.weight(i);
    double gap = kInf, near = 0.0, total = 0.0;
    for (const ObjectFootprint& o : objects) {
      gap = std::min(gap, FootprintGap(o, s));
      const double d = field.Distance(s, o.centre);
      const double a = field.Kernel(d);
      total += a;
      if (d <= options.gripper_width) near += a;
    }
    if (gap < options.clearance) continue;
    ++result.admissible;
    const std::tuple<double, double, double, int> key{near, total, -gap, i};
    if (std::get<3>(best) < 0 || key < best) best = key;
  }
  if (std::get<3>(best) < 0) {
    result.status = EmptyAreaStatus::kNoCandidate;
    std::ostringstream s;
    if (candidates.empty()) {
      s << "the region has no neurons (is the shared workspace empty?)";
    } else {
      s << "none of the " << candidates.size() << " neurons of the region keeps "
        << 1e3 * options.clearance << " mm from the footprints of the " << objects.size()
        << " objects";
    }
    result.message = s.str();
    return result;
  }
  result.status = EmptyAreaStatus::kFound;
  result.neuron = std::get<3>(best);
  result.position = map.weight(result.neuron);
  result.activity = std::get<0>(best);
  result.total_activity = std::get<1>(best);
  result.gap = -std::get<2>(best);
  return result;
}

EmptyArea FindEmptyArea(const SpaceMap& map, const SharedWorkspace& shared,
                        const std::vector<ObjectFootprint>& objects,
                        const EmptyAreaOptions& options) {
  return FindEmptyArea(map, shared.neurons, objects, options);
}

}  // namespace bodyspace::learn
