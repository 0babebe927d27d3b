#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "learn/gng_graph.h"
#include "learn/space_map.h"

namespace bodyspace::learn {

// How a growing neural gas decides where and when to grow. Both strategies share the network
// (learn/gng_graph.h) and the SpaceMap they produce.
enum class GngStrategy {
  kPaper,    // Bhat & Mohan 2018: grow at the input when the winner's low-pass error exceeds a
             // vigilance (learn/gng_paper.h)
  kFritzke,  // Fritzke 1995: insert a unit every lambda signals where the accumulated error is
             // largest (learn/gng_fritzke.h)
};
const char* ToString(GngStrategy strategy);
// "paper" or "fritzke"; false for anything else.
bool ParseGngStrategy(const std::string& text, GngStrategy* strategy);

// Which pairs of neurons a signal connects (the lateral weights W_ij, step (f) of the paper).
enum class GngEdgeRule {
  // The best and second-best unit of the same signal: Fritzke's rule, Martinetz & Schulten's
  // competitive Hebbian learning, which induces the Delaunay graph restricted to the data.
  kBestAndSecond,
  // The winners of two successive signals ("successive best winning neurons k and i"): edges
  // follow the babbling trajectory.
  kSuccessiveWinners,
  // Both: the trajectory edges plus the Delaunay ones.
  kBoth,
};
const char* ToString(GngEdgeRule rule);
bool ParseGngEdgeRule(const std::string& text, GngEdgeRule* rule);

// The paper's growth rule (Bhat & Mohan 2018, steps a-g). See learn/gng_paper.h for how its
// error term is read, and why.
struct PaperGngOptions {
  // Time constant of the winner's low-pass error, in the neuron's own wins (paper: 10).
  double tau_e = 10.0;
  // Growth threshold on the low-pass error, dimensionless in [0, 1) (paper: 0.25).
  double vigilance = 0.25;
  // Width of the error kernel, m; 0: scaled to the babbled space (below, and gng_paper.h).
  double sigma_e = 0.0;
  // With sigma_e = 0: sigma_e = sigma_e_scale * V^(1/3), V the volume the training points
  // occupy, counted in cubes of occupancy_voxel (m). 0.084 gives maps of about the paper's
  // 478 neurons (448-498 in tests/bench/gng_bench.cc) and, on its maps' extent, their spacing
  // (median edge 39 mm against the original 40 mm).
  double sigma_e_scale = 0.084;
  double occupancy_voxel = 0.05;
  // Winner and neighbour learning rates, dimensionless (paper: 0.04, 0.0006).
  double e_w = 0.04;
  double e_n = 0.0006;
  // Edges whose age (wins of an end that did not refresh the edge) exceeds this are pruned
  // (paper: 25).
  int age_max = 25;
  GngEdgeRule edge_rule = GngEdgeRule::kBestAndSecond;
  // Successive winners are linked only when their signals are closer than this, m: a larger
  // step is a gap in the babbling (a pause, points dropped by a height cut), not a movement.
  double max_link_distance = 0.1;
  // Share of its error the winner keeps after spawning a neuron (0: reset), in [0, 1).
  double error_after_growth = 0.0;

  bool IsValid(std::string* error) const;
};

// Fritzke, "A growing neural gas network learns topologies" (NIPS 7, 1995), with the
// published defaults; made fast as Fiser, Faigl & Kulich 2013 (uniform grid, lazy error decay).
struct FritzkeGngOptions {
  int lambda = 100;       // signals between insertions
  double e_b = 0.2;       // winner learning rate
  double e_n = 0.006;     // neighbour learning rate
  double alpha = 0.5;     // error decrease of the two units an insertion splits
  int age_max = 50;       // edges older than this (signals) are pruned
  double decay = 0.995;   // error decay per signal (Fritzke's d)
  int max_neurons = 478;  // insertion stops at this size (the paper's TX map)

  bool IsValid(std::string* error) const;
};

struct GngOptions {
  GngStrategy strategy = GngStrategy::kPaper;
  PaperGngOptions paper;
  FritzkeGngOptions fritzke;
  // Seeds the initial neurons' draw; same seed, same signals: same map.
  std::uint64_t seed = 1;

  bool IsValid(std::string* error) const;
};

struct GngCounters {
  std::int64_t signals = 0;
  std::int64_t insertions = 0;       // neurons grown
  std::int64_t removed_neurons = 0;  // neurons left without connections
  std::int64_t removed_edges = 0;    // connections pruned by age or split by an insertion
};

// An online growing neural gas: Initialise() once, then Present() signals in order.
// Snapshot() can be taken at any time (growth figures). Not thread-safe.
class GngLearner {
 public:
  // `options` must be valid (IsValid); the learner is not initialised yet.
  static std::unique_ptr<GngLearner> Create(const GngOptions& options);
  virtual ~GngLearner() = default;

  // Places the initial neuron(s) at samples drawn (with the seed) from `samples`, i.e. from the
  // input distribution as both Fritzke and the paper do. `samples` must not be empty.
  virtual void Initialise(const Points3& samples) = 0;
  // One learning step with input `signal` (m).
  virtual void Present(const Eigen::Vector3d& signal) = 0;
  // The next signal does not continue the movement of the last one (a new epoch, a gap).
  virtual void BreakSequence() {}
  // Signals the strategy needs before its map is representative (Fritzke's grows one unit per
  // lambda signals); the trainer replays the data until then.
  virtual std::int64_t MinimumSignals() const { return 0; }
  virtual GngStrategy strategy() const = 0;
  // Parameters the strategy derived from the data at Initialise() (for manifests).
  virtual nlohmann::json ResolvedParameters() const { return nlohmann::json::object(); }

  bool initialised() const { return initialised_; }
  const GngGraph& graph() const { return graph_; }
  const GngCounters& counters() const { return counters_; }
  int num_neurons() const { return graph_.num_nodes(); }
  SpaceMap Snapshot() const { return graph_.ToSpaceMap(); }

 protected:
  // Removes the neurons of `orphans` that are still alive and have no links.
  void RemoveOrphans(std::vector<int>* orphans);

  GngGraph graph_;
  GngCounters counters_;
  bool initialised_ = false;
};

}  // namespace bodyspace::learn
