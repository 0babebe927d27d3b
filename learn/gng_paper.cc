#include "learn/gng_paper.h"

#include <cassert>
#include <cmath>
#include <cstdint>
#include <unordered_set>

namespace bodyspace::learn {

PaperGng::PaperGng(const PaperGngOptions& options, std::uint64_t seed)
    : options_(options), rng_(seed) {}

double OccupiedVolume(const Points3& points, double voxel) {
  std::unordered_set<std::uint64_t> cells;
  cells.reserve(static_cast<size_t>(points.rows()));
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    std::uint64_t key = 0;
    for (int a = 0; a < 3; ++a) {
      // 21 bits per axis: +-52 km at 5 cm, far beyond any cell.
      const auto c = static_cast<std::int64_t>(std::floor(points(i, a) / voxel)) + (1 << 20);
      key = (key << 21) | (static_cast<std::uint64_t>(c) & 0x1fffff);
    }
    cells.insert(key);
  }
  return static_cast<double>(cells.size()) * voxel * voxel * voxel;
}

nlohmann::json PaperGng::ResolvedParameters() const {
  return {{"sigma_e_m", sigma_e_},
          {"sigma_e_automatic", options_.sigma_e <= 0.0},
          {"occupied_volume_m3", occupied_volume_}};
}

double PaperGng::Mismatch(double distance) const {
  return 1.0 - std::exp(-distance * distance * inv_two_sigma2_);
}

void PaperGng::Initialise(const Points3& samples) {
  assert(samples.rows() > 0 && !initialised_);
  sigma_e_ = options_.sigma_e;
  if (sigma_e_ <= 0.0) {
    occupied_volume_ = OccupiedVolume(samples, options_.occupancy_voxel);
    sigma_e_ = options_.sigma_e_scale * std::cbrt(occupied_volume_);
  }
  inv_two_sigma2_ = 1.0 / (2.0 * sigma_e_ * sigma_e_);
  // (a) one neuron at a sample of the input distribution.
  const auto k = static_cast<Eigen::Index>(rng_() % static_cast<std::uint64_t>(samples.rows()));
  graph_.AddNode(samples.row(k).transpose(), 0.0);
  initialised_ = true;
}

void PaperGng::Present(const Eigen::Vector3d& signal) {
  assert(initialised_);
  ++counters_.signals;
  // (c) winner and runner-up.
  int winner, second;
  double d2_winner, d2_second;
  graph_.TwoNearest(signal, &winner, &d2_winner, &second, &d2_second);

  // (d) the winner's low-pass error, in its own time; grow at the signal past the vigilance.
  double& error = graph_.error(winner);
  error += (Mismatch(std::sqrt(d2_winner)) - error) / options_.tau_e;
  const bool grow = error > options_.vigilance;
  if (grow) error *= options_.error_after_growth;

  // (e) adapt the winner and its lateral neighbours.
  graph_.MoveTowards(winner, signal, options_.e_w);
  for (const GngGraph::Link& l : graph_.links(winner)) {
    graph_.MoveTowards(l.node, signal, options_.e_n);
  }

  // (f) lateral weights: age the winner's connections and prune the old ones (Fritzke's order:
  // age, refresh, prune, with refreshed edges ending at age 0), then connect.
  const int edges_before = graph_.num_edges();
  graph_.AgeEdges(winner, -1, options_.age_max, &orphans_);
  counters_.removed_edges += edges_before - graph_.num_edges();
  int current = winner;
  if (grow) {
    // The new neuron takes the signal; the old winner is its runner-up.
    current = graph_.AddNode(signal, 0.0);
    graph_.Connect(current, winner);
    ++counters_.insertions;
  } else if (second >= 0 && (options_.edge_rule == GngEdgeRule::kBestAndSecond ||
                             options_.edge_rule == GngEdgeRule::kBoth)) {
    graph_.Connect(winner, second);
  }
  if ((options_.edge_rule == GngEdgeRule::kSuccessiveWinners ||
       options_.edge_rule == GngEdgeRule::kBoth) &&
      previous_ >= 0 && graph_.alive(previous_) && previous_ != current &&
      (signal - previous_signal_).norm() <= options_.max_link_distance) {
    graph_.Connect(previous_, current);
  }

  // (g) neurons whose last edge was just pruned.
  RemoveOrphans(&orphans_);

  previous_ = current;
  previous_signal_ = signal;
}

}  // namespace bodyspace::learn
