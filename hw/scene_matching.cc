#include "hw/scene_matching.h"

#include <algorithm>
#include <set>
#include <tuple>

namespace bodyspace::hw {

SceneMatch MatchToPlannedScene(const io::Scene& truth, const io::Scene& planned,
                               const io::Catalogue& catalogue, double max_distance) {
  std::vector<std::tuple<double, int, int>> pairs;  // distance, truth index, planned index
  for (int t = 0; t < static_cast<int>(truth.objects.size()); ++t) {
    for (int p = 0; p < static_cast<int>(planned.objects.size()); ++p) {
      const io::SceneObject& a = truth.objects[t];
      const io::SceneObject& b = planned.objects[p];
      if (a.kind != b.kind) continue;
      const double d = (a.position.head<2>() - b.position.head<2>()).norm();
      if (d <= max_distance) pairs.emplace_back(d, t, p);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  std::vector<int> planned_of(truth.objects.size(), -1);
  std::vector<char> used(planned.objects.size(), 0);
  SceneMatch out;
  for (const auto& [d, t, p] : pairs) {
    if (planned_of[t] >= 0 || used[p]) continue;
    planned_of[t] = p;
    used[p] = 1;
    out.distances.push_back(d);
  }
  std::set<std::string> planned_ids;
  for (const io::SceneObject& o : planned.objects) planned_ids.insert(o.id);
  out.truth_as_planned = truth;
  for (int t = 0; t < static_cast<int>(truth.objects.size()); ++t) {
    io::SceneObject& o = out.truth_as_planned.objects[t];
    std::string id = o.id;
    if (planned_of[t] >= 0) {
      id = planned.objects[planned_of[t]].id;
    } else {
      out.unseen.push_back(o.id);
      while (planned_ids.count(id) != 0) id += "_unseen";
    }
    o.id = id;
  }
  // Filled holes are "<stand id>/h<k>": they follow their stand.
  for (io::SceneObject& o : out.truth_as_planned.objects) {
    if (!catalogue.Get(o.kind).IsStand()) continue;
    for (std::string& hole : o.filled) {
      const std::size_t slash = hole.find('/');
      if (slash == std::string::npos) continue;
      hole = o.id + hole.substr(slash);
    }
  }
  for (int p = 0; p < static_cast<int>(planned.objects.size()); ++p) {
    if (!used[p]) out.phantoms.push_back(planned.objects[p].id);
  }
  return out;
}

}  // namespace bodyspace::hw
