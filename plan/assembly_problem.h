#pragma once

#include <map>
#include <set>
#include <string>
#include <vector>

#include "io/catalogue.h"
#include "io/scene.h"

namespace bodyspace::plan {

// What is asked: put every fuse of the scene that can go somewhere into a free hole of a stand
// of its kind, completing as many stands as possible. `excluded` lists sub-tasks the planner
// must not use (after the simulator rejected them): "<arm>:<part>" keys; `excluded_placements`
// single placements, "<arm>:<part>><hole>": the arm may still take the part to another hole.
struct AssemblyProblem {
  io::Scene scene;
  std::set<std::string> excluded;             // "<arm>:<part>"
  std::set<std::string> excluded_placements;  // "<arm>:<part>><hole>"
  // Why each excluded sub-task or placement was excluded (same keys), for the report.
  std::vector<std::pair<std::string, std::string>> exclusion_reasons;
  // Parts no arm may grasp and holes no part may go into: their detected pose is too uncertain
  // for the fingers' capture range or the insertion's play (ScreenUncertainty).
  std::set<std::string> refused_parts;
  std::set<std::string> refused_holes;
  // m, how far from a part's grasp point (by part id) and from a hole's axis (by hole name) the
  // verification accepts the TCP and the carried part's axis: the world's tolerances less the
  // belief's error and the object's own pose bound. A planner aims well inside them; parts and
  // holes not named here keep the planner's own reach tolerance.
  std::map<std::string, double> grasp_tolerances;
  std::map<std::string, double> insertion_tolerances;

  static std::string Key(const std::string& arm, const std::string& part) {
    return arm + ":" + part;
  }
  static std::string PlacementKey(const std::string& arm, const std::string& part,
                                  const std::string& hole) {
    return Key(arm, part) + ">" + hole;
  }
  bool Excluded(const std::string& arm, const std::string& part) const {
    return excluded.count(Key(arm, part)) != 0 || refused_parts.count(part) != 0;
  }
  bool ExcludedPlacement(const std::string& arm, const std::string& part,
                         const std::string& hole) const {
    return excluded_placements.count(PlacementKey(arm, part, hole)) != 0 ||
           refused_holes.count(hole) != 0;
  }
};

}  // namespace bodyspace::plan
