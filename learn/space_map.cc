#include "learn/space_map.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <unordered_set>
#include <utility>

#include "io/error.h"

namespace bodyspace::learn {

SpaceMap::SpaceMap(Points3 weights, std::vector<SpaceEdge> edges)
    : weights_(std::move(weights)), edges_(std::move(edges)) {
  const int n = num_neurons();
  Require(n >= 1, "SpaceMap", "a map needs at least one neuron");
  Require(weights_.allFinite(), "SpaceMap", "neuron weights must be finite");
  std::unordered_set<std::uint64_t> seen;
  seen.reserve(edges_.size() * 2);
  for (const SpaceEdge& e : edges_) {
    const std::string where =
        "SpaceMap: edge (" + std::to_string(e.a) + ", " + std::to_string(e.b) + ")";
    Require(e.a >= 0 && e.a < n && e.b >= 0 && e.b < n, where,
            "neuron index outside 0.." + std::to_string(n - 1));
    Require(e.a != e.b, where, "a neuron cannot connect to itself");
    Require(e.age >= 0, where, "negative age");
    const auto lo = static_cast<std::uint64_t>(std::min(e.a, e.b));
    const auto hi = static_cast<std::uint64_t>(std::max(e.a, e.b));
    Require(seen.insert((hi << 32) | lo).second, where, "edge listed twice");
  }
  BuildAdjacency();
}

SpaceMap SpaceMap::FromFiles(const io::SpaceMapFiles& files) {
  return SpaceMap(files.nodes, files.edges);
}

io::SpaceMapFiles SpaceMap::ToFiles() const { return {weights_, edges_}; }

SpaceMap SpaceMap::Load(const std::filesystem::path& artifact_dir) {
  return FromFiles(io::ReadSpaceMapArtifact(artifact_dir));
}

void SpaceMap::BuildAdjacency() {
  const int n = num_neurons();
  offsets_.assign(static_cast<size_t>(n) + 1, 0);
  for (const SpaceEdge& e : edges_) {
    ++offsets_[e.a + 1];
    ++offsets_[e.b + 1];
  }
  for (int i = 0; i < n; ++i) offsets_[i + 1] += offsets_[i];
  adjacency_.assign(static_cast<size_t>(offsets_[n]), 0);
  std::vector<int> fill(offsets_.begin(), offsets_.end() - 1);
  for (const SpaceEdge& e : edges_) {
    adjacency_[fill[e.a]++] = e.b;
    adjacency_[fill[e.b]++] = e.a;
  }
  for (int i = 0; i < n; ++i) {
    std::sort(adjacency_.begin() + offsets_[i], adjacency_.begin() + offsets_[i + 1]);
  }
}

double SpaceMap::MeanDegree() const { return empty() ? 0.0 : 2.0 * num_edges() / num_neurons(); }

bool SpaceMap::Connected(int a, int b) const {
  const std::span<const int> nb = Neighbours(a);
  return std::binary_search(nb.begin(), nb.end(), b);
}

double SpaceMap::EdgeLength(const SpaceEdge& e) const {
  return (weights_.row(e.a) - weights_.row(e.b)).norm();
}

std::vector<double> SpaceMap::EdgeLengths() const {
  std::vector<double> lengths;
  lengths.reserve(edges_.size());
  for (const SpaceEdge& e : edges_) lengths.push_back(EdgeLength(e));
  return lengths;
}

int SpaceMap::Nearest(const Eigen::Vector3d& p, double* distance) const {
  int best = -1;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (int i = 0; i < num_neurons(); ++i) {
    const double d2 = (weights_.row(i).transpose() - p).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = i;
    }
  }
  if (distance != nullptr) *distance = std::sqrt(best_d2);
  return best;
}

void SpaceMap::TwoNearest(const Eigen::Vector3d& p, int* first, int* second, double* d_first,
                          double* d_second) const {
  int b1 = -1, b2 = -1;
  double d1 = std::numeric_limits<double>::infinity(), d2 = d1;
  for (int i = 0; i < num_neurons(); ++i) {
    const double d = (weights_.row(i).transpose() - p).squaredNorm();
    if (d < d1) {
      b2 = b1;
      d2 = d1;
      b1 = i;
      d1 = d;
    } else if (d < d2) {
      b2 = i;
      d2 = d;
    }
  }
  *first = b1;
  *second = b2;
  if (d_first != nullptr) *d_first = std::sqrt(d1);
  if (d_second != nullptr) *d_second = std::sqrt(d2);
}

std::vector<int> SpaceMap::ComponentLabels(int* count) const {
  const int n = num_neurons();
  std::vector<int> label(static_cast<size_t>(n), -1);
  std::vector<int> stack;
  int components = 0;
  for (int s = 0; s < n; ++s) {
    if (label[s] >= 0) continue;
    label[s] = components;
    stack.push_back(s);
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      for (int j : Neighbours(i)) {
        if (label[j] < 0) {
          label[j] = components;
          stack.push_back(j);
        }
      }
    }
    ++components;
  }
  if (count != nullptr) *count = components;
  return label;
}

Eigen::AlignedBox3d SpaceMap::Bounds() const {
  Eigen::AlignedBox3d box;
  for (int i = 0; i < num_neurons(); ++i) box.extend(weight(i));
  return box;
}

}  // namespace bodyspace::learn
