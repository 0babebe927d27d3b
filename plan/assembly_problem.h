#pragma once

#include <set>
#include <string>
#include <vector>

#include "io/catalogue.h"
#include "io/scene.h"

namespace bodyspace::plan {

// What is asked: put every fuse of the scene that can go somewhere into a free hole of a stand
// of its kind, completing as many stands as possible. `excluded` lists sub-tasks the planner
// must not use (after the simulator rejected them): "<arm>:<part>" keys.
struct AssemblyProblem {
  io::Scene scene;
  std::set<std::string> excluded;  // "<arm>:<part>"
  // Why each excluded sub-task was excluded (same keys), for the report.
  std::vector<std::pair<std::string, std::string>> exclusion_reasons;

  static std::string Key(const std::string& arm, const std::string& part) {
    return arm + ":" + part;
  }
  bool Excluded(const std::string& arm, const std::string& part) const {
    return excluded.count(Key(arm, part)) != 0;
  }
};

}  // namespace bodyspace::plan
