#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "learn/reward_field.h"
#include "learn/space_map.h"

namespace bodyspace::learn {

// How strongly a lateral connection couples its two neurons.
enum class EdgeWeighting {
  kUnit,           // every connection alike (the graph's combinatorial Laplacian)
  kInverseLength,  // median edge length / edge length: short connections couple more
};
const char* ToString(EdgeWeighting weighting);
bool ParseEdgeWeighting(const std::string& text, EdgeWeighting* weighting);

struct ValueFieldOptions {
  // Screening mu of (L + mu I) v = r, relative to one unit connection. Reward spreads about
  // 1 / sqrt(mu) connections before it fades: 0.01 gives ~10 connections, a few map widths'
  // worth of a 40 mm map across the 0.5 m shared band. Larger mu localises the field.
  double screening = 0.01;
  EdgeWeighting weighting = EdgeWeighting::kUnit;
  // Row additions / deletions of the factor before it is computed afresh, bounding the
  // round-off that accumulates in modifications.
  int refactor_interval = 64;

  bool IsValid(std::string* error) const;
};

enum class PathStatus { kNotRun, kReached, kUnreachable, kStuck, kInvalidQuery };
const char* ToString(PathStatus status);

// Via points from one neuron to another along lateral connections.
struct ViaPointPath {
  PathStatus status = PathStatus::kNotRun;
  std::string message;
  std::vector<int> neurons;  // start ... goal
  Points3 via_points;        // their weights, m
  double length = 0.0;       // m along the via points

  bool reached() const { return status == PathStatus::kReached; }
};

struct ValueFieldStats {
  int factorisations = 0;
  int row_updates = 0;  // rows deleted (occupied) or added back (freed) in the cached factor
  int solves = 0;
  double factorisation_time_s = 0.0;  // total
  double update_time_s = 0.0;         // total
  double last_solve_time_s = 0.0;     // the latest solve alone (two triangular solves)
};

// The value field of Bhat & Mohan 2018's lateral connections ("links permit spreading of
// activity in the direction of the gradient of value field"), computed as the screened
// Poisson problem on the map graph
//   (L + mu I) v = r,   L = D - W the graph Laplacian of the lateral weights,
// with neurons occupied by objects held at v = 0 (their rows and columns replaced by those of
// the identity: an absorbing obstacle). At a free neuron without reward, v_i is a weighted
// mean of its free neighbours' values shrunk by D_i / (D_i + mu) < 1, so v has no local maximum
// away from the reward: climbing to the best neighbour strictly increases v and ends at the
// goal whenever a free path exists (the harmonic-function planners of Connolly, Burns & Weiss
// 1990, on a graph).
//
// Solved with CHOLMOD: a simplicial LDL' factor is computed once per map; occupying or freeing
// a neuron deletes or re-adds its row (cholmod_rowdel / cholmod_rowadd, rank-2 modifications),
// so a scene change costs O(fill of one row) instead of a factorisation, and a solve is two
// sparse triangular solves. Not thread-safe; movable, not copyable.
class ValueField {
 public:
  // Factorises the map's system (no neuron occupied). Throws Error if CHOLMOD fails.
  // `options` must be valid.
  explicit ValueField(const SpaceMap& map, const ValueFieldOptions& options = {});
  ~ValueField();
  ValueField(ValueField&&) noexcept;
  ValueField& operator=(ValueField&&) noexcept;
  ValueField(const ValueField&) = delete;
  ValueField& operator=(const ValueField&) = delete;

  const SpaceMap& map() const;
  const ValueFieldOptions& options() const;

  // Neurons occupied by objects (learn/space_objects.h: OccupiedNeurons). The factor follows
  // lazily, at the next solve.
  void SetOccupied(const std::vector<int>& neurons);
  void Occupy(int neuron);
  void Release(int neuron);
  bool IsOccupied(int neuron) const;
  int num_occupied() const;

  // v for a per-neuron reward r (occupied neurons' reward is ignored, their value is 0).
  Eigen::VectorXd Solve(const Eigen::VectorXd& reward);
  Eigen::VectorXd Solve(const RewardField& reward) { return Solve(reward.values()); }

  // Climbs the field of a unit reward at `goal` from `start`. Both ends count as free for
  // this query (a part is picked up where it stands and carried to a stand), every other
  // occupied neuron is avoided.
  ViaPointPath Climb(int start, int goal);
  // Between the best-matching units of two places.
  ViaPointPath Climb(const Eigen::Vector3d& from, const Eigen::Vector3d& to);

  const ValueFieldStats& stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bodyspace::learn
