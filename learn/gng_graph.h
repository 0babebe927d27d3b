#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "learn/gng_grid.h"
#include "learn/space_map.h"

namespace bodyspace::learn {

// The mutable network a growing neural gas learns: neuron slots (weight, local error), an edge
// pool with ages, adjacency lists and a uniform grid for the best-unit search. Both GNG
// strategies share it; it knows nothing of when to grow or prune. Slots of removed neurons and
// edges are reused (free lists), so ids stay stable while the network lives and results are
// deterministic; ToSpaceMap() compacts them.
class GngGraph {
 public:
  struct Link {
    int node;  // the neighbour
    int edge;  // id in the edge pool
  };
  struct Edge {
    int a = -1;  // -1: free slot
    int b = -1;
    int age = 0;
  };

  GngGraph();

  int AddNode(const Eigen::Vector3d& p, double error = 0.0);
  // The neuron must have no links left.
  void RemoveNode(int id);
  void MoveNode(int id, const Eigen::Vector3d& p);
  // Moves `id` by `rate` of the way to `target`.
  void MoveTowards(int id, const Eigen::Vector3d& target, double rate) {
    MoveNode(id, positions_[id] + rate * (target - positions_[id]));
  }

  int FindEdge(int a, int b) const;
  // Creates the edge a-b, or refreshes it; its age becomes 0. Returns its id.
  int Connect(int a, int b);
  void RemoveEdge(int edge);
  // Adds one to the age of every edge of `id` except `keep` (an edge id, or -1), removes the
  // edges older than `age_max`, and appends neighbours left without links to `orphans`.
  void AgeEdges(int id, int keep, int age_max, std::vector<int>* orphans);

  void TwoNearest(const Eigen::Vector3d& q, int* first, double* d2_first, int* second,
                  double* d2_second) const {
    grid_.TwoNearest(q, positions_, first, d2_first, second, d2_second);
  }

  bool alive(int id) const { return alive_[id] != 0; }
  int capacity() const { return static_cast<int>(positions_.size()); }
  int num_nodes() const { return num_nodes_; }
  int num_edges() const { return num_edges_; }
  const Eigen::Vector3d& position(int id) const { return positions_[id]; }
  const std::vector<Link>& links(int id) const { return links_[id]; }
  const Edge& edge(int id) const { return edges_[id]; }
  double& error(int id) { return errors_[id]; }
  double error(int id) const { return errors_[id]; }
  std::vector<double>& errors() { return errors_; }

  // The live network as an immutable map, neurons in slot order.
  SpaceMap ToSpaceMap() const;

 private:
  void MaybeRebuildGrid();
  void RebuildGrid();

  std::vector<Eigen::Vector3d> positions_;
  std::vector<double> errors_;
  std::vector<char> alive_;
  std::vector<int> cell_of_;
  std::vector<char> outside_;  // the weight lies outside the grid's bounds
  std::vector<std::vector<Link>> links_;
  std::vector<int> free_nodes_;
  int num_nodes_ = 0;

  std::vector<Edge> edges_;
  std::vector<int> free_edges_;
  int num_edges_ = 0;

  GngGrid grid_;
  int grid_design_nodes_ = 0;  // node count the cell size was chosen for
  int nodes_outside_grid_ = 0;
};

}  // namespace bodyspace::learn
