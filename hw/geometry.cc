#include "hw/geometry.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>
#include <utility>

namespace bodyspace::hw {

double SegmentSegmentClosestPoints(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1,
                                   const Eigen::Vector3d& p2, const Eigen::Vector3d& q2,
                                   Eigen::Vector3d* c1, Eigen::Vector3d* c2) {
  // Ericson, Real-Time Collision Detection, 5.1.9 (ClosestPtSegmentSegment).
  constexpr double kEpsilon = 1e-18;  // squared length (m^2) below which a segment is a point
  const Eigen::Vector3d d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0.0, t = 0.0;
  if (a <= kEpsilon && e <= kEpsilon) {
    // Both are points.
  } else if (a <= kEpsilon) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= kEpsilon) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2);
      const double denom = a * e - b * b;  // >= 0; zero for parallel segments
      // For (nearly) parallel segments any s gives a valid t; s = 0 is as good as any.
      s = denom > 1e-14 * a * e ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  *c1 = p1 + s * d1;
  *c2 = p2 + t * d2;
  return (*c1 - *c2).norm();
}

double SegmentSegmentDistance(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1,
                              const Eigen::Vector3d& p2, const Eigen::Vector3d& q2) {
  Eigen::Vector3d c1, c2;
  return SegmentSegmentClosestPoints(p1, q1, p2, q2, &c1, &c2);
}

double CapsuleDistance(const Capsule& a, const Capsule& b) {
  return SegmentSegmentDistance(a.a, a.b, b.a, b.b) - a.radius - b.radius;
}

double PointBoxDistance(const Eigen::Vector3d& p, const Box& box) {
  const Eigen::Vector3d outside =
      (box.min - p).cwiseMax(p - box.max).cwiseMax(Eigen::Vector3d::Zero());
  return outside.norm();
}

double SegmentBoxDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Box& box) {
  assert((box.min.array() <= box.max.array()).all());
  // The squared distance from a + t (b - a) to the box is convex and piecewise quadratic in
  // t, with pieces bounded where a coordinate crosses a face plane. On each piece every axis is
  // below, inside or above its slab, so the quadratic's minimum is found in closed form; the
  // smallest over the pieces is exact.
  const Eigen::Vector3d d = b - a;
  std::array<double, 8> cuts;
  int n = 0;
  cuts[n++] = 0.0;
  for (int k = 0; k < 3; ++k) {
    if (d[k] == 0.0) continue;
    for (const double bound : {box.min[k], box.max[k]}) {
      const double t = (bound - a[k]) / d[k];
      if (t > 0.0 && t < 1.0) cuts[n++] = t;
    }
  }
  cuts[n++] = 1.0;
  // Insertion sort: at most eight values (std::sort trips GCC's -Warray-bounds on them).
  for (int i = 1; i < n; ++i) {
    for (int j = i; j > 0 && cuts[j - 1] > cuts[j]; --j) std::swap(cuts[j - 1], cuts[j]);
  }
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i + 1 < n; ++i) {
    const double t0 = cuts[i], t1 = cuts[i + 1];
    const double mid = 0.5 * (t0 + t1);
    // f(t) = A t^2 + 2 B t + C over the axes outside their slab on this piece.
    double qa = 0.0, qb = 0.0, qc = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double x = a[k] + mid * d[k];
      double bound;
      if (x < box.min[k]) {
        bound = box.min[k];
      } else if (x > box.max[k]) {
        bound = box.max[k];
      } else {
        continue;
      }
      const double o = a[k] - bound;
      qa += d[k] * d[k];
      qb += o * d[k];
      qc += o * o;
    }
    double t = t0;
    if (qa > 0.0) t = std::clamp(-qb / qa, t0, t1);
    const double f0 = qa * t0 * t0 + 2 * qb * t0 + qc;
    const double f1 = qa * t1 * t1 + 2 * qb * t1 + qc;
    const double ft = qa * t * t + 2 * qb * t + qc;
    best = std::min({best, f0, f1, ft});
    if (best <= 0.0) return 0.0;
  }
  return std::sqrt(std::max(best, 0.0));
}

double CapsuleBoxDistance(const Capsule& c, const Box& box) {
  return SegmentBoxDistance(c.a, c.b, box) - c.radius;
}

}  // namespace bodyspace::hw
