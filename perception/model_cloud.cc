#include "perception/model_cloud.h"

#include <cmath>
#include <vector>

#include "io/error.h"

namespace bodyspace::perception {

namespace {

void AddDisc(double cx, double cy, double r, double z, double s,
             std::vector<Eigen::Vector3d>* out) {
  for (double x = -r + 0.5 * s; x < r; x += s) {
    for (double y = -r + 0.5 * s; y < r; y += s) {
      if (x * x + y * y <= r * r) out->emplace_back(cx + x, cy + y, z);
    }
  }
}

// An upright circular wall from z0 to z1.
void AddWall(double cx, double cy, double r, double z0, double z1, double s,
             std::vector<Eigen::Vector3d>* out) {
  const int around = std::max(8, static_cast<int>(std::ceil(2.0 * M_PI * r / s)));
  for (double z = z0 + 0.5 * s; z < z1; z += s) {
    for (int k = 0; k < around; ++k) {
      const double a = 2.0 * M_PI * (k + 0.5) / around;
      out->emplace_back(cx + r * std::cos(a), cy + r * std::sin(a), z);
    }
  }
}

}  // namespace

io::Points3 SampleModelSurface(const io::ObjectKind& kind, double s) {
  Require(s > 1e-5, "model cloud", "spacing must be positive");
  std::vector<Eigen::Vector3d> pts;
  const double h = kind.height;
  if (kind.shape == io::ShapeKind::kCylinder) {
    const double r = 0.5 * kind.diameter;
    AddDisc(0, 0, r, h, s, &pts);
    AddWall(0, 0, r, 0.0, h, s, &pts);
  } else {
    const double hl = 0.5 * kind.length, hw = 0.5 * kind.width;
    for (double x = -hl + 0.5 * s; x < hl; x += s) {
      for (double y = -hw + 0.5 * s; y < hw; y += s) {
        bool in_hole = false;
        for (const io::HoleSpec& hole : kind.holes) {
          const double dx = x - hole.local_x, r = 0.5 * hole.diameter;
          in_hole = in_hole || dx * dx + y * y < r * r;
        }
        if (!in_hole) pts.emplace_back(x, y, h);
      }
    }
    for (double z = 0.5 * s; z < h; z += s) {
      for (double x = -hl + 0.5 * s; x < hl; x += s) {
        pts.emplace_back(x, -hw, z);
        pts.emplace_back(x, hw, z);
      }
      for (double y = -hw + 0.5 * s; y < hw; y += s) {
        pts.emplace_back(-hl, y, z);
        pts.emplace_back(hl, y, z);
      }
    }
    for (const io::HoleSpec& hole : kind.holes) {
      const double r = 0.5 * hole.diameter;
      AddWall(hole.local_x, 0, r, h - hole.depth, h, s, &pts);
      AddDisc(hole.local_x, 0, r, h - hole.depth, s, &pts);
    }
  }
  io::Points3 out(static_cast<Eigen::Index>(pts.size()), 3);
  for (std::size_t i = 0; i < pts.size(); ++i)
    out.row(static_cast<Eigen::Index>(i)) = pts[i].transpose();
  return out;
}

}  // namespace bodyspace::perception
