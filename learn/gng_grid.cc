#include "learn/gng_grid.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace bodyspace::learn {

void GngGrid::Reset(const Eigen::AlignedBox3d& bounds, double cell_size, int max_cells) {
  assert(!bounds.isEmpty() && cell_size > 0.0 && max_cells >= 1);
  origin_ = bounds.min();
  const Eigen::Vector3d extent = bounds.sizes();
  cell_ = cell_size;
  // Grow the cells until the count fits (a flat or degenerate extent needs few cells).
  for (;;) {
    long total = 1;
    for (int a = 0; a < 3; ++a) {
      n_[a] = std::max(1, static_cast<int>(std::ceil(extent[a] / cell_)));
      total *= n_[a];
    }
    if (total <= max_cells) break;
    cell_ *= 1.25;
  }
  inv_cell_ = 1.0 / cell_;
  cells_.assign(static_cast<size_t>(n_[0]) * n_[1] * n_[2], {});
}

int GngGrid::CellOf(const Eigen::Vector3d& p) const {
  int c[3];
  for (int a = 0; a < 3; ++a) {
    const double f = (p[a] - origin_[a]) * inv_cell_;
    // Clamp in floating point first: a far outlier must not overflow the int conversion.
    c[a] = static_cast<int>(std::clamp(f, 0.0, static_cast<double>(n_[a] - 1)));
  }
  return (c[2] * n_[1] + c[1]) * n_[0] + c[0];
}

void GngGrid::Erase(int id, int cell) {
  std::vector<int>& v = cells_[cell];
  const auto it = std::find(v.begin(), v.end(), id);
  assert(it != v.end());
  *it = v.back();
  v.pop_back();
}

bool GngGrid::Inside(const Eigen::Vector3d& p) const {
  for (int a = 0; a < 3; ++a) {
    const double f = (p[a] - origin_[a]) * inv_cell_;
    if (!(f >= 0.0 && f <= n_[a])) return false;
  }
  return true;
}

int GngGrid::Locate(const Eigen::Vector3d& p, bool* inside) const {
  int c[3];
  bool in = true;
  for (int a = 0; a < 3; ++a) {
    const double f = (p[a] - origin_[a]) * inv_cell_;
    in = in && f >= 0.0 && f <= n_[a];
    c[a] = static_cast<int>(std::clamp(f, 0.0, static_cast<double>(n_[a] - 1)));
  }
  *inside = in;
  return (c[2] * n_[1] + c[1]) * n_[0] + c[0];
}

void GngGrid::TwoNearest(const Eigen::Vector3d& q, const std::vector<Eigen::Vector3d>& positions,
                         int* first, double* d2_first, int* second, double* d2_second) const {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  int i1 = -1, i2 = -1;
  double b1 = kInf, b2 = kInf;
  // Per axis: the query's cell, and its distances to that cell's lower and upper faces
  // (negative when the query lies outside the grid on that side, where there are no cells).
  int c[3];
  double below[3], above[3];
  for (int a = 0; a < 3; ++a) {
    const double f = (q[a] - origin_[a]) * inv_cell_;
    c[a] = static_cast<int>(std::clamp(f, 0.0, static_cast<double>(n_[a] - 1)));
    below[a] = q[a] - (origin_[a] + c[a] * cell_);
    above[a] = origin_[a] + (c[a] + 1) * cell_ - q[a];
  }
  // Squared distance from the query to the slab of cells at offset d along axis a. The
  // outermost cells extend to infinity outwards, which only matters at d = 0.
  auto slab2 = [&](int a, int d) {
    double gap = 0.0;
    if (d > 0) gap = above[a] + (d - 1) * cell_;
    if (d < 0) gap = below[a] + (-d - 1) * cell_;
    return gap > 0.0 ? gap * gap : 0.0;
  };
  for (int r = 0;; ++r) {
    const int x0 = std::max(c[0] - r, 0), x1 = std::min(c[0] + r, n_[0] - 1);
    const int y0 = std::max(c[1] - r, 0), y1 = std::min(c[1] + r, n_[1] - 1);
    const int z0 = std::max(c[2] - r, 0), z1 = std::min(c[2] + r, n_[2] - 1);
    for (int z = z0; z <= z1; ++z) {
      const int dz = z - c[2];
      const double lz = slab2(2, dz);
      if (lz >= b2) continue;
      const bool z_shell = std::abs(dz) == r;
      for (int y = y0; y <= y1; ++y) {
        const int dy = y - c[1];
        const double lyz = lz + slab2(1, dy);
        if (lyz >= b2) continue;
        const bool yz_shell = z_shell || std::abs(dy) == r;
        const int row = (z * n_[1] + y) * n_[0];
        for (int x = x0; x <= x1; ++x) {
          const int dx = x - c[0];
          // Cells of the inner rings were visited already.
          if (!yz_shell && std::abs(dx) != r) continue;
          if (lyz + slab2(0, dx) >= b2) continue;
          for (int id : cells_[row + x]) {
            const double d2 = (positions[id] - q).squaredNorm();
            if (d2 < b2) {
              if (d2 < b1) {
                i2 = i1;
                b2 = b1;
                i1 = id;
                b1 = d2;
              } else {
                i2 = id;
                b2 = d2;
              }
            }
          }
        }
      }
    }
    const bool whole_grid =
        x0 == 0 && y0 == 0 && z0 == 0 && x1 == n_[0] - 1 && y1 == n_[1] - 1 && z1 == n_[2] - 1;
    if (whole_grid) break;
    // Anything not yet visited lies beyond a face of the visited block.
    double bound = kInf;
    for (int a = 0; a < 3; ++a) {
      if (c[a] - r > 0) bound = std::min(bound, below[a] + r * cell_);
      if (c[a] + r < n_[a] - 1) bound = std::min(bound, above[a] + r * cell_);
    }
    if (bound > 0.0 && bound * bound >= b2) break;
  }
  *first = i1;
  *d2_first = b1;
  *second = i2;
  *d2_second = b2;
}

}  // namespace bodyspace::learn
