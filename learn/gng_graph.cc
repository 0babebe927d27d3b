#include "learn/gng_graph.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace bodyspace::learn {
namespace {

// About two neurons per cell: the best and second-best unit are then almost always found in
// the query's cell and its 26 neighbours, and few cells are empty.
constexpr double kNodesPerCell = 2.0;

}  // namespace

GngGraph::GngGraph() {
  grid_.Reset(Eigen::AlignedBox3d(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones()), 1.0, 1);
}

int GngGraph::AddNode(const Eigen::Vector3d& p, double error) {
  int id;
  if (!free_nodes_.empty()) {
    id = free_nodes_.back();
    free_nodes_.pop_back();
    positions_[id] = p;
    errors_[id] = error;
    alive_[id] = 1;
    links_[id].clear();
  } else {
    id = capacity();
    positions_.push_back(p);
    errors_.push_back(error);
    alive_.push_back(1);
    cell_of_.push_back(0);
    outside_.push_back(0);
    links_.emplace_back();
  }
  ++num_nodes_;
  bool inside;
  cell_of_[id] = grid_.Locate(p, &inside);
  grid_.Insert(id, cell_of_[id]);
  outside_[id] = inside ? 0 : 1;
  nodes_outside_grid_ += outside_[id];
  MaybeRebuildGrid();
  return id;
}

void GngGraph::RemoveNode(int id) {
  assert(alive(id) && links_[id].empty());
  grid_.Erase(id, cell_of_[id]);
  nodes_outside_grid_ -= outside_[id];
  outside_[id] = 0;
  alive_[id] = 0;
  free_nodes_.push_back(id);
  --num_nodes_;
  MaybeRebuildGrid();
}

void GngGraph::MoveNode(int id, const Eigen::Vector3d& p) {
  positions_[id] = p;
  bool inside;
  const int cell = grid_.Locate(p, &inside);
  if (cell != cell_of_[id]) {
    grid_.Erase(id, cell_of_[id]);
    grid_.Insert(id, cell);
    cell_of_[id] = cell;
  }
  if (inside == (outside_[id] != 0)) {
    outside_[id] = inside ? 0 : 1;
    nodes_outside_grid_ += inside ? -1 : 1;
    MaybeRebuildGrid();
  }
}

int GngGraph::FindEdge(int a, int b) const {
  for (const Link& l : links_[a]) {
    if (l.node == b) return l.edge;
  }
  return -1;
}

int GngGraph::Connect(int a, int b) {
  assert(a != b && alive(a) && alive(b));
  const int existing = FindEdge(a, b);
  if (existing >= 0) {
    edges_[existing].age = 0;
    return existing;
  }
  int e;
  if (!free_edges_.empty()) {
    e = free_edges_.back();
    free_edges_.pop_back();
  } else {
    e = static_cast<int>(edges_.size());
    edges_.emplace_back();
  }
  edges_[e] = {a, b, 0};
  links_[a].push_back({b, e});
  links_[b].push_back({a, e});
  ++num_edges_;
  return e;
}

void GngGraph::RemoveEdge(int edge) {
  Edge& e = edges_[edge];
  assert(e.a >= 0);
  for (int end : {e.a, e.b}) {
    std::vector<Link>& v = links_[end];
    for (size_t k = 0; k < v.size(); ++k) {
      if (v[k].edge == edge) {
        v[k] = v.back();
        v.pop_back();
        break;
      }
    }
  }
  e = Edge{};
  free_edges_.push_back(edge);
  --num_edges_;
}

void GngGraph::AgeEdges(int id, int keep, int age_max, std::vector<int>* orphans) {
  std::vector<Link>& v = links_[id];
  for (size_t k = 0; k < v.size();) {
    const Link l = v[k];
    if (l.edge == keep || ++edges_[l.edge].age <= age_max) {
      ++k;
      continue;
    }
    // RemoveEdge swaps the last link into slot k, which is examined next.
    RemoveEdge(l.edge);
    if (links_[l.node].empty()) orphans->push_back(l.node);
  }
}

SpaceMap GngGraph::ToSpaceMap() const {
  std::vector<int> index(positions_.size(), -1);
  Points3 weights(num_nodes_, 3);
  int n = 0;
  for (int id = 0; id < capacity(); ++id) {
    if (!alive(id)) continue;
    index[id] = n;
    weights.row(n++) = positions_[id].transpose();
  }
  std::vector<SpaceEdge> edges;
  edges.reserve(static_cast<size_t>(num_edges_));
  for (const Edge& e : edges_) {
    if (e.a < 0) continue;
    edges.push_back({index[e.a], index[e.b], e.age});
  }
  return SpaceMap(std::move(weights), std::move(edges));
}

void GngGraph::MaybeRebuildGrid() {
  const int n = num_nodes_;
  if (n == 0) return;
  const bool grown = n > 2 * std::max(grid_design_nodes_, 4);
  const bool shrunk = grid_design_nodes_ > 16 && n < grid_design_nodes_ / 4;
  const bool spilled = nodes_outside_grid_ > std::max(4, n / 8);
  if (grown || shrunk || spilled) RebuildGrid();
}

void GngGraph::RebuildGrid() {
  Eigen::AlignedBox3d box;
  for (int id = 0; id < capacity(); ++id) {
    if (alive(id)) box.extend(positions_[id]);
  }
  // Room for the network to spread before the next rebuild; a flat or single-point extent
  // still gets a volume so the cell size stays finite.
  const double largest = std::max(box.sizes().maxCoeff(), 1e-3);
  const Eigen::Vector3d pad = (0.1 * box.sizes()).cwiseMax(0.05 * largest);
  box.extend(box.min() - pad);
  box.extend(box.max() + pad);
  const Eigen::Vector3d e = box.sizes();
  const int n = num_nodes_;
  const double cell = std::cbrt(e.prod() * kNodesPerCell / n);
  grid_.Reset(box, cell, 4 * n + 64);
  nodes_outside_grid_ = 0;
  for (int id = 0; id < capacity(); ++id) {
    if (!alive(id)) continue;
    bool inside;
    cell_of_[id] = grid_.Locate(positions_[id], &inside);
    grid_.Insert(id, cell_of_[id]);
    outside_[id] = inside ? 0 : 1;
    nodes_outside_grid_ += outside_[id];
  }
  grid_design_nodes_ = n;
}

}  // namespace bodyspace::learn
