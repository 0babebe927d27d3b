#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace bodyspace::learn {

// A uniform grid over neuron weights for exact best / second-best unit queries, the first of
// the two accelerations of Fiser, Faigl & Kulich, "Growing neural gas efficiently"
// (Neurocomputing 104, 2013). Cells are cubes; the outermost layer of cells extends to
// infinity, so points outside the bounds are still stored and found exactly (the grid is then
// only slower, and its owner rebuilds it over the new extent).
//
// The grid stores ids; positions stay with the owner and are passed to queries. Not
// thread-safe for concurrent modification; const queries may run in parallel.
class GngGrid {
 public:
  // Lays cells of about `cell_size` (m) over `bounds`, at most `max_cells` of them, and empties
  // the grid.
  void Reset(const Eigen::AlignedBox3d& bounds, double cell_size, int max_cells);

  int CellOf(const Eigen::Vector3d& p) const;
  // CellOf and Inside at once.
  int Locate(const Eigen::Vector3d& p, bool* inside) const;
  void Insert(int id, int cell) { cells_[cell].push_back(id); }
  void Erase(int id, int cell);
  bool Inside(const Eigen::Vector3d& p) const;

  // The two stored ids closest to `q` with their squared distances; -1 / infinity when the grid
  // holds fewer. Ties go to the id found first (deterministic for a given history).
  void TwoNearest(const Eigen::Vector3d& q, const std::vector<Eigen::Vector3d>& positions,
                  int* first, double* d2_first, int* second, double* d2_second) const;

  int num_cells() const { return static_cast<int>(cells_.size()); }
  double cell_size() const { return cell_; }

 private:
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  double cell_ = 1.0;
  double inv_cell_ = 1.0;
  int n_[3] = {1, 1, 1};
  std::vector<std::vector<int>> cells_ = std::vector<std::vector<int>>(1);
};

}  // namespace bodyspace::learn
