#include "hw/capsule_fit.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "io/error.h"

namespace bodyspace::hw {
namespace {

struct Circle {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double radius = 0.0;
  bool Contains(const Eigen::Vector2d& p) const {
    return (p - centre).norm() <= radius * (1.0 + 1e-12) + 1e-12;
  }
};

Circle FromTwo(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return {0.5 * (a + b), 0.5 * (a - b).norm()};
}

Circle FromThree(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  const Eigen::Vector2d ab = b - a, ac = c - a;
  const double d = 2.0 * (ab.x() * ac.y() - ab.y() * ac.x());
  if (std::abs(d) < 1e-18) {  // collinear: the widest pair
    Circle best = FromTwo(a, b);
    for (const Circle& c2 : {FromTwo(a, c), FromTwo(b, c)}) {
      if (c2.radius > best.radius) best = c2;
    }
    return best;
  }
  const double ab2 = ab.squaredNorm(), ac2 = ac.squaredNorm();
  const Eigen::Vector2d centre =
      a + Eigen::Vector2d(ac.y() * ab2 - ab.y() * ac2, ab.x() * ac2 - ac.x() * ab2) / d;
  return {centre, (centre - a).norm()};
}

// Welzl's smallest enclosing circle, iterative form (expected linear time on shuffled points).
Circle SmallestEnclosingCircle(const std::vector<Eigen::Vector2d>& p) {
  Circle c{p[0], 0.0};
  for (std::size_t i = 1; i < p.size(); ++i) {
    if (c.Contains(p[i])) continue;
    c = {p[i], 0.0};
    for (std::size_t j = 0; j < i; ++j) {
      if (c.Contains(p[j])) continue;
      c = FromTwo(p[i], p[j]);
      for (std::size_t k = 0; k < j; ++k) {
        if (!c.Contains(p[k])) c = FromThree(p[i], p[j], p[k]);
      }
    }
  }
  return c;
}

double CapsuleVolume(double radius, double length) {
  return M_PI * radius * radius * length + 4.0 / 3.0 * M_PI * radius * radius * radius;
}

// Two unit vectors completing `u` to an orthonormal basis.
void Perpendiculars(const Eigen::Vector3d& u, Eigen::Vector3d* e1, Eigen::Vector3d* e2) {
  const Eigen::Vector3d helper =
      std::abs(u.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  *e1 = u.cross(helper).normalized();
  *e2 = u.cross(*e1);
}

}  // namespace

CapsuleFit FitCapsuleAlong(const std::vector<Eigen::Vector3d>& points,
                           const Eigen::Vector3d& axis) {
  const Eigen::Vector3d u = axis.normalized();
  Eigen::Vector3d e1, e2;
  Perpendiculars(u, &e1, &e2);
  std::vector<Eigen::Vector2d> flat(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) flat[i] = {e1.dot(points[i]), e2.dot(points[i])};
  // Welzl's expected time needs a random order; a fixed shuffle keeps the fit reproducible.
  std::vector<Eigen::Vector2d> shuffled = flat;
  std::shuffle(shuffled.begin(), shuffled.end(), std::mt19937(7));
  const Circle circle = SmallestEnclosingCircle(shuffled);
  const double r = circle.radius;
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double t = u.dot(points[i]);
    const double d2 = (flat[i] - circle.centre).squaredNorm();
    const double cap = std::sqrt(std::max(0.0, r * r - d2));
    lo = std::min(lo, t + cap);
    hi = std::max(hi, t - cap);
  }
  CapsuleFit fit;
  const Eigen::Vector3d on_axis = circle.centre.x() * e1 + circle.centre.y() * e2;
  if (lo <= hi) {
    fit.a = on_axis + lo * u;
    fit.b = on_axis + hi * u;
    fit.radius = r;
  } else {
    // Short enough for a sphere: its centre midway, its radius the farthest point.
    fit.a = fit.b = on_axis + 0.5 * (lo + hi) * u;
    for (const Eigen::Vector3d& p : points) fit.radius = std::max(fit.radius, (p - fit.a).norm());
  }
  fit.volume = CapsuleVolume(fit.radius, fit.length());
  return fit;
}

CapsuleFit FitCapsule(const std::vector<Eigen::Vector3d>& points, const std::string& what) {
  if (points.empty()) throw Error(what + ": no vertices to fit a capsule to");
  for (const Eigen::Vector3d& p : points) {
    if (!p.allFinite()) throw Error(what + ": a vertex is not finite");
  }
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : points) scatter += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> pca(scatter);
  std::vector<Eigen::Vector3d> starts;
  for (int k = 2; k >= 0; --k) starts.push_back(pca.eigenvectors().col(k));
  starts.push_back(Eigen::Vector3d::UnitX());
  starts.push_back(Eigen::Vector3d::UnitY());
  starts.push_back(Eigen::Vector3d::UnitZ());

  CapsuleFit best;
  best.volume = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& start : starts) {
    Eigen::Vector3d u = start.normalized();
    CapsuleFit here = FitCapsuleAlong(points, u);
    for (double step = 0.2; step > 1e-3;) {
      Eigen::Vector3d e1, e2;
      Perpendiculars(u, &e1, &e2);
      bool moved = false;
      const Eigen::Vector3d directions[] = {e1, -e1, e2, -e2};
      for (const Eigen::Vector3d& d : directions) {
        const Eigen::Vector3d v = (std::cos(step) * u + std::sin(step) * d).normalized();
        const CapsuleFit trial = FitCapsuleAlong(points, v);
        if (trial.volume < here.volume * (1.0 - 1e-9)) {
          here = trial;
          u = v;
          moved = true;
          break;
        }
      }
      if (!moved) step *= 0.5;
    }
    if (here.volume < best.volume) best = here;
  }
  return best;
}

}  // namespace bodyspace::hw
