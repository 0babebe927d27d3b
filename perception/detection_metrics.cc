#include "perception/detection_metrics.h"

#include <algorithm>
#include <cmath>
#include <tuple>

namespace bodyspace::perception {

SceneComparison CompareScenes(const io::Scene& truth, const io::Scene& detected,
                              const io::Catalogue& catalogue, double match_distance) {
  SceneComparison c;
  c.truth_objects = static_cast<int>(truth.objects.size());
  c.detected_objects = static_cast<int>(detected.objects.size());
  std::vector<std::tuple<double, int, int>> pairs;
  for (int t = 0; t < c.truth_objects; ++t) {
    for (int d = 0; d < c.detected_objects; ++d) {
      const double dist =
          (truth.objects[t].position.head<2>() - detected.objects[d].position.head<2>()).norm();
      if (dist <= match_distance) pairs.emplace_back(dist, t, d);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  std::vector<int> truth_to(static_cast<std::size_t>(c.truth_objects), -1);
  std::vector<bool> used(static_cast<std::size_t>(c.detected_objects), false);
  for (const auto& [dist, t, d] : pairs) {
    if (truth_to[static_cast<std::size_t>(t)] >= 0 || used[static_cast<std::size_t>(d)]) continue;
    truth_to[static_cast<std::size_t>(t)] = d;
    used[static_cast<std::size_t>(d)] = true;
  }
  for (int t = 0; t < c.truth_objects; ++t) {
    ObjectMatch m;
    m.truth = t;
    m.detected = truth_to[static_cast<std::size_t>(t)];
    if (m.detected >= 0) {
      const io::SceneObject& a = truth.objects[static_cast<std::size_t>(t)];
      const io::SceneObject& b = detected.objects[static_cast<std::size_t>(m.detected)];
      ++c.matched;
      m.distance = (a.position.head<2>() - b.position.head<2>()).norm();
      m.kind_correct = a.kind == b.kind;
      if (m.kind_correct) {
        ++c.kind_correct;
        const io::ObjectKind& kind = catalogue.Get(a.kind);
        if (kind.shape == io::ShapeKind::kBox) {
          double dy = std::fmod(std::abs(a.yaw - b.yaw), M_PI);
          m.yaw_error = std::min(dy, M_PI - dy);
        }
        if (kind.IsStand()) {
          c.stand_errors.push_back(m.distance);
          c.stand_yaw_errors.push_back(m.yaw_error);
          const std::vector<io::HoleInWorld> th = io::HolesOf(a, kind), dh = io::HolesOf(b, kind);
          for (const io::HoleInWorld& h : th) {
            const io::HoleInWorld* nearest = nullptr;
            double best = 1e300;
            for (const io::HoleInWorld& g : dh) {
              const double e = (h.top - g.top).norm();
              if (e < best) {
                best = e;
                nearest = &g;
              }
            }
            if (nearest == nullptr) continue;
            ++c.holes;
            c.hole_errors.push_back(best);
            if (nearest->filled == h.filled) ++c.hole_state_correct;
          }
        } else {
          c.part_errors.push_back(m.distance);
        }
      }
    }
    c.matches.push_back(m);
  }
  c.false_positives = c.detected_objects - c.matched;
  return c;
}

}  // namespace bodyspace::perception
