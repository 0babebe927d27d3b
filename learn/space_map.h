#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <span>
#include <vector>

#include "io/point_cloud.h"
#include "io/space_map_format.h"

namespace bodyspace::learn {

using Points3 = io::Points3;
using SpaceEdge = io::SpaceMapEdge;

// A learnt map of one arm's peripersonal space (Bhat & Mohan 2018, "Internal Model for
// Peripersonal Space Representation"): neurons with sensory weights s_i (world frame, m) and
// undirected lateral connections W_ij that carry each connection's age. Immutable once built;
// the growing network that produces it lives in the GNG learners (learn/gng.h).
class SpaceMap {
 public:
  SpaceMap() = default;
  // Validates the content (at least one neuron, finite weights, edges within range, no
  // self-connections, no duplicates); throws Error otherwise.
  SpaceMap(Points3 weights, std::vector<SpaceEdge> edges);

  static SpaceMap FromFiles(const io::SpaceMapFiles& files);
  io::SpaceMapFiles ToFiles() const;
  // Reads and verifies a "space-map" artifact directory (io::ReadSpaceMapArtifact).
  static SpaceMap Load(const std::filesystem::path& artifact_dir);

  bool empty() const { return weights_.rows() == 0; }
  int num_neurons() const { return static_cast<int>(weights_.rows()); }
  int num_edges() const { return static_cast<int>(edges_.size()); }
  const Points3& weights() const { return weights_; }
  Eigen::Vector3d weight(int i) const { return weights_.row(i).transpose(); }
  const std::vector<SpaceEdge>& edges() const { return edges_; }

  // Neurons laterally connected to `i`, ascending.
  std::span<const int> Neighbours(int i) const {
    return {adjacency_.data() + offsets_[i], adjacency_.data() + offsets_[i + 1]};
  }
  int Degree(int i) const { return offsets_[i + 1] - offsets_[i]; }
  double MeanDegree() const;
  bool Connected(int a, int b) const;
  double EdgeLength(const SpaceEdge& e) const;
  std::vector<double> EdgeLengths() const;  // m, in edges() order

  // Best-matching unit of `p` (exhaustive: maps hold hundreds of neurons), and its distance.
  int Nearest(const Eigen::Vector3d& p, double* distance = nullptr) const;
  // Best and second-best units; second is -1 for a one-neuron map.
  void TwoNearest(const Eigen::Vector3d& p, int* first, int* second, double* d_first = nullptr,
                  double* d_second = nullptr) const;

  // Connected component of every neuron (0-based labels) and how many there are.
  std::vector<int> ComponentLabels(int* count = nullptr) const;
  Eigen::AlignedBox3d Bounds() const;

 private:
  void BuildAdjacency();

  Points3 weights_;
  std::vector<SpaceEdge> edges_;
  std::vector<int> offsets_ = {0};  // CSR: neighbours of i are adjacency_[offsets_[i], ..[i+1])
  std::vector<int> adjacency_;
};

}  // namespace bodyspace::learn
