#include "learn/gng_fritzke.h"

#include <cassert>
#include <cmath>

namespace bodyspace::learn {
namespace {

// Renormalise the stored errors before 1 / scale overflows the exponent range of double.
constexpr double kMinScale = 1e-150;

}  // namespace

FritzkeGng::FritzkeGng(const FritzkeGngOptions& options, std::uint64_t seed)
    : options_(options), rng_(seed) {}

void FritzkeGng::Initialise(const Points3& samples) {
  assert(samples.rows() > 0 && !initialised_);
  // Two units at samples of the input distribution (Fritzke: "according to P(xi)"); distinct
  // samples when the data has them, so the two do not start on top of each other.
  const auto n = static_cast<std::uint64_t>(samples.rows());
  const auto a = static_cast<Eigen::Index>(rng_() % n);
  auto b = static_cast<Eigen::Index>(rng_() % n);
  for (int tries = 0; tries < 16 && samples.row(b) == samples.row(a); ++tries) {
    b = static_cast<Eigen::Index>(rng_() % n);
  }
  graph_.AddNode(samples.row(a).transpose(), 0.0);
  graph_.AddNode(samples.row(b).transpose(), 0.0);
  initialised_ = true;
}

std::int64_t FritzkeGng::MinimumSignals() const {
  // One unit per lambda signals up to the size limit, then 20 % more to settle.
  return static_cast<std::int64_t>(1.2 * options_.lambda * options_.max_neurons);
}

void FritzkeGng::Present(const Eigen::Vector3d& signal) {
  assert(initialised_);
  ++counters_.signals;
  int s1, s2;
  double d2_1, d2_2;
  graph_.TwoNearest(signal, &s1, &d2_1, &s2, &d2_2);

  graph_.error(s1) += d2_1 / scale_;
  graph_.MoveTowards(s1, signal, options_.e_b);
  for (const GngGraph::Link& l : graph_.links(s1)) {
    graph_.MoveTowards(l.node, signal, options_.e_n);
  }
  // Age, prune, then refresh s1-s2: the same result as Fritzke's age, refresh, prune.
  const int edges_before = graph_.num_edges();
  graph_.AgeEdges(s1, -1, options_.age_max, &orphans_);
  counters_.removed_edges += edges_before - graph_.num_edges();
  if (s2 >= 0) graph_.Connect(s1, s2);
  RemoveOrphans(&orphans_);

  if (counters_.signals % options_.lambda == 0 && graph_.num_nodes() < options_.max_neurons) {
    Insert();
  }
  scale_ *= options_.decay;
  if (scale_ < kMinScale) Renormalise();
}

void FritzkeGng::Insert() {
  // q: largest error (stored errors share one scale, so they compare directly).
  int q = -1;
  double best = -1.0;
  for (int id = 0; id < graph_.capacity(); ++id) {
    if (graph_.alive(id) && graph_.error(id) > best) {
      best = graph_.error(id);
      q = id;
    }
  }
  if (q < 0) return;
  int f = -1, qf = -1;
  best = -1.0;
  for (const GngGraph::Link& l : graph_.links(q)) {
    if (graph_.error(l.node) > best) {
      best = graph_.error(l.node);
      f = l.node;
      qf = l.edge;
    }
  }
  if (f < 0) return;
  const Eigen::Vector3d middle = 0.5 * (graph_.position(q) + graph_.position(f));
  graph_.RemoveEdge(qf);
  ++counters_.removed_edges;
  graph_.error(q) *= options_.alpha;
  graph_.error(f) *= options_.alpha;
  const int r = graph_.AddNode(middle, graph_.error(q));
  graph_.Connect(q, r);
  graph_.Connect(r, f);
  ++counters_.insertions;
}

void FritzkeGng::Renormalise() {
  for (double& e : graph_.errors()) e *= scale_;
  scale_ = 1.0;
}

}  // namespace bodyspace::learn
