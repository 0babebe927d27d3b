#include "hw/geometry.h"

#include <gtest/gtest.h>

#include <limits>
#include <random>

namespace bodyspace::hw {
namespace {

Eigen::Vector3d RandomPoint(std::mt19937_64* rng, double scale = 1.0) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return Eigen::Vector3d(u(*rng), u(*rng), u(*rng));
}

// Brute force: the closest pair over a dense sampling of both segments, refined by sampling
// finer around the best pair. Always >= the true distance, and close to it.
double SampledSegmentDistance(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1,
                              const Eigen::Vector3d& p2, const Eigen::Vector3d& q2) {
  constexpr int kSteps = 400;
  double best = std::numeric_limits<double>::infinity();
  double best_s = 0, best_t = 0;
  for (int i = 0; i <= kSteps; ++i) {
    const Eigen::Vector3d a = p1 + (q1 - p1) * (double(i) / kSteps);
    for (int j = 0; j <= kSteps; ++j) {
      const double d = (a - (p2 + (q2 - p2) * (double(j) / kSteps))).norm();
      if (d < best) best = d, best_s = double(i) / kSteps, best_t = double(j) / kSteps;
    }
  }
  for (int i = -kSteps; i <= kSteps; ++i) {
    const double s = std::clamp(best_s + i / (double(kSteps) * kSteps), 0.0, 1.0);
    for (int j = -50; j <= 50; ++j) {
      const double t = std::clamp(best_t + j / (50.0 * kSteps), 0.0, 1.0);
      best = std::min(best, (p1 + (q1 - p1) * s - (p2 + (q2 - p2) * t)).norm());
    }
  }
  return best;
}

double SampledSegmentBoxDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                 const Box& box) {
  constexpr int kSteps = 20000;
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= kSteps; ++i) {
    best = std::min(best, PointBoxDistance(a + (b - a) * (double(i) / kSteps), box));
  }
  return best;
}

TEST(SegmentSegmentDistance, KnownCases) {
  const Eigen::Vector3d o = Eigen::Vector3d::Zero(), x = Eigen::Vector3d::UnitX(),
                        y = Eigen::Vector3d::UnitY(), z = Eigen::Vector3d::UnitZ();
  // Crossing at right angles, one above the other.
  EXPECT_NEAR(SegmentSegmentDistance(-x, x, z - y, z + y), 1.0, 1e-15);
  // Intersecting.
  EXPECT_NEAR(SegmentSegmentDistance(-x, x, -y, y), 0.0, 1e-15);
  // Parallel, overlapping in extent.
  EXPECT_NEAR(SegmentSegmentDistance(o, x, y, y + 2 * x), 1.0, 1e-15);
  // Parallel, disjoint in extent: end to end.
  EXPECT_NEAR(SegmentSegmentDistance(o, x, 3 * x + y, 4 * x + y), std::hypot(2.0, 1.0), 1e-15);
  // Collinear with a gap.
  EXPECT_NEAR(SegmentSegmentDistance(o, x, 2 * x, 3 * x), 1.0, 1e-15);
  // Degenerate: point to segment, point to point.
  EXPECT_NEAR(SegmentSegmentDistance(z, z, -x, x), 1.0, 1e-15);
  EXPECT_NEAR(SegmentSegmentDistance(-x, x, 2 * x + y, 2 * x + y), std::sqrt(2.0), 1e-15);
  EXPECT_NEAR(SegmentSegmentDistance(z, z, o, o), 1.0, 1e-15);
  // Symmetric in its arguments.
  EXPECT_DOUBLE_EQ(SegmentSegmentDistance(o, x, y, z), SegmentSegmentDistance(y, z, o, x));
}

TEST(SegmentSegmentDistance, MatchesBruteForceSampling) {
  std::mt19937_64 rng(21);
  for (int n = 0; n < 150; ++n) {
    const Eigen::Vector3d p1 = RandomPoint(&rng), q1 = RandomPoint(&rng), p2 = RandomPoint(&rng);
    Eigen::Vector3d q2 = RandomPoint(&rng);
    if (n % 10 == 0) q2 = p2 + (q1 - p1) * 0.7;  // parallel pairs too
    const double exact = SegmentSegmentDistance(p1, q1, p2, q2);
    const double sampled = SampledSegmentDistance(p1, q1, p2, q2);
    EXPECT_LE(exact, sampled + 1e-12) << n;  // nothing sampled is closer than the exact value
    EXPECT_NEAR(exact, sampled, 3e-4) << n;  // the sampling's resolution
  }
}

TEST(CapsuleDistance, SubtractsBothRadii) {
  const Capsule a{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0), 0.1};
  const Capsule b{Eigen::Vector3d(0.5, 0.5, -1), Eigen::Vector3d(0.5, 0.5, 1), 0.2};
  EXPECT_NEAR(CapsuleDistance(a, b), 0.5 - 0.3, 1e-15);
  const Capsule c{Eigen::Vector3d(0.5, 0.1, -1), Eigen::Vector3d(0.5, 0.1, 1), 0.2};
  EXPECT_NEAR(CapsuleDistance(a, c), -0.2, 1e-15);  // overlapping
  // A capsule's surface point: the distance from it to the other capsule is the reported one.
  std::mt19937_64 rng(22);
  for (int n = 0; n < 100; ++n) {
    const Capsule p{RandomPoint(&rng), RandomPoint(&rng), 0.05};
    const Capsule q{RandomPoint(&rng, 0.5) + Eigen::Vector3d(3, 0, 0),
                    RandomPoint(&rng, 0.5) + Eigen::Vector3d(3, 0, 0), 0.1};
    EXPECT_NEAR(CapsuleDistance(p, q) + 0.15, SampledSegmentDistance(p.a, p.b, q.a, q.b), 3e-4);
  }
}

TEST(SegmentBoxDistance, KnownCases) {
  const Box box{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 2, 3)};
  // Through the box.
  EXPECT_EQ(SegmentBoxDistance(Eigen::Vector3d(-1, 1, 1), Eigen::Vector3d(2, 1, 1), box), 0.0);
  // Fully inside.
  EXPECT_EQ(SegmentBoxDistance(Eigen::Vector3d(0.2, 1, 1), Eigen::Vector3d(0.8, 1, 2), box), 0.0);
  // Parallel to a face above it.
  EXPECT_NEAR(SegmentBoxDistance(Eigen::Vector3d(-5, 1, 4), Eigen::Vector3d(5, 1, 4), box), 1.0,
              1e-15);
  // Passing an edge diagonally: (2, -1 + 4t, 3 + 2t) is closest to the edge x = 1, y = 0,
  // z = 3 at t = 0.2, where the squared distance is 1 + 0.2^2 + 0.4^2.
  EXPECT_NEAR(SegmentBoxDistance(Eigen::Vector3d(2, -1, 3), Eigen::Vector3d(2, 3, 5), box),
              std::sqrt(1.2), 1e-12);
  // Towards a corner, ending before it.
  EXPECT_NEAR(SegmentBoxDistance(Eigen::Vector3d(3, 4, 5), Eigen::Vector3d(2, 3, 4), box),
              std::sqrt(3.0), 1e-15);
  // A point.
  EXPECT_NEAR(SegmentBoxDistance(Eigen::Vector3d(1, 1, -2), Eigen::Vector3d(1, 1, -2), box), 2.0,
              1e-15);
}

TEST(SegmentBoxDistance, MatchesBruteForceSampling) {
  std::mt19937_64 rng(23);
  const Box box{Eigen::Vector3d(-0.2, -0.3, -0.4), Eigen::Vector3d(0.5, 0.1, 0.2)};
  int touching = 0;
  for (int n = 0; n < 300; ++n) {
    const Eigen::Vector3d a = RandomPoint(&rng, 1.5), b = RandomPoint(&rng, 1.5);
    const double exact = SegmentBoxDistance(a, b, box);
    const double sampled = SampledSegmentBoxDistance(a, b, box);
    EXPECT_LE(exact, sampled + 1e-12) << n;
    EXPECT_NEAR(exact, sampled, 3e-4) << n;  // sampling step 2.6e-4 m at most
    touching += exact == 0.0;
  }
  EXPECT_GT(touching, 10);  // both regimes are exercised
  EXPECT_LT(touching, 290);
}

TEST(CapsuleBoxDistance, NegativeWhenOverlapping) {
  const Box box{Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(0, 1, 1)};
  EXPECT_NEAR(
      CapsuleBoxDistance({Eigen::Vector3d(0.5, 0, 0), Eigen::Vector3d(0.5, 0, 2), 0.1}, box), 0.4,
      1e-15);
  EXPECT_NEAR(
      CapsuleBoxDistance({Eigen::Vector3d(0.05, 0, 0), Eigen::Vector3d(0.05, 0, 2), 0.1}, box),
      -0.05, 1e-15);
  EXPECT_NEAR(
      CapsuleBoxDistance({Eigen::Vector3d(-0.5, 0, 0), Eigen::Vector3d(-0.5, 0, 2), 0.1}, box),
      -0.1, 1e-15);
}

TEST(PointBoxDistance, InsideAndOutside) {
  const Box box{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 1, 1)};
  EXPECT_EQ(PointBoxDistance(Eigen::Vector3d(0.5, 0.5, 0.5), box), 0.0);
  EXPECT_NEAR(PointBoxDistance(Eigen::Vector3d(2, 0.5, 0.5), box), 1.0, 1e-15);
  EXPECT_NEAR(PointBoxDistance(Eigen::Vector3d(2, 2, 2), box), std::sqrt(3.0), 1e-15);
}

}  // namespace
}  // namespace bodyspace::hw
