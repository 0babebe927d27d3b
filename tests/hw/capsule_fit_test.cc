#include "hw/capsule_fit.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>

#include "hw/geometry.h"
#include "hw/mesh_import.h"
#include "io/error.h"
#include "tests/hw/hw_test_util.h"

namespace bodyspace::hw {
namespace {

using ::testing::HasSubstr;

double CapsuleDistance(const CapsuleFit& c, const Eigen::Vector3d& p) {
  const Eigen::Vector3d ab = c.b - c.a;
  const double t =
      ab.squaredNorm() > 0 ? std::clamp((p - c.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
  return (p - (c.a + t * ab)).norm();
}

// Points on the surface of a capsule around a-b of radius r.
std::vector<Eigen::Vector3d> CapsuleSurface(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                            double r, int n, std::mt19937_64* rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(-0.3, 1.3);
  std::vector<Eigen::Vector3d> points;
  while (static_cast<int>(points.size()) < n) {
    const double t = u(*rng);
    const Eigen::Vector3d dir = Eigen::Vector3d(g(*rng), g(*rng), g(*rng)).normalized();
    const Eigen::Vector3d centre = a + std::clamp(t, 0.0, 1.0) * (b - a);
    Eigen::Vector3d p = centre + r * dir;
    // Keep only points on the true surface (the hemispheres beyond the ends, the side between).
    const Eigen::Vector3d axis = (b - a).normalized();
    if (t > 0.0 && t < 1.0) p = centre + r * (dir - dir.dot(axis) * axis).normalized();
    points.push_back(p);
  }
  return points;
}

TEST(CapsuleFit, RecoversACapsuleFromItsSurface) {
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::Vector3d a = Eigen::Vector3d::Random() * 0.3;
    const Eigen::Vector3d b = a + Eigen::Vector3d::Random().normalized() * (0.1 + 0.1 * trial);
    const double r = 0.03 + 0.01 * trial;
    const std::vector<Eigen::Vector3d> points = CapsuleSurface(a, b, r, 3000, &rng);
    const CapsuleFit fit = FitCapsule(points, "surface");
    for (const Eigen::Vector3d& p : points) EXPECT_LE(CapsuleDistance(fit, p), fit.radius + 1e-9);
    const double truth = M_PI * r * r * (b - a).norm() + 4.0 / 3.0 * M_PI * r * r * r;
    EXPECT_LT(fit.volume, 1.03 * truth) << "trial " << trial;
    EXPECT_NEAR(fit.radius, r, 0.02 * r);
  }
}

TEST(CapsuleFit, ContainsABoxAndPrefersItsLongSide) {
  std::vector<Eigen::Vector3d> corners;
  for (int i = 0; i < 8; ++i) {
    corners.emplace_back(i & 1 ? 0.4 : -0.4, i & 2 ? 0.05 : -0.05, i & 4 ? 0.03 : -0.03);
  }
  const CapsuleFit fit = FitCapsule(corners, "box");
  for (const Eigen::Vector3d& p : corners) EXPECT_LE(CapsuleDistance(fit, p), fit.radius + 1e-9);
  EXPECT_GT(std::abs((fit.b - fit.a).normalized().x()), 0.99);
  EXPECT_NEAR(fit.radius, std::hypot(0.05, 0.03), 1e-6);
}

TEST(CapsuleFit, ASingleClusterBecomesASphere) {
  const std::vector<Eigen::Vector3d> points = {{0.1, 0, 0},  {-0.1, 0, 0}, {0, 0.1, 0},
                                               {0, -0.1, 0}, {0, 0, 0.1},  {0, 0, -0.1}};
  const CapsuleFit fit = FitCapsule(points, "octahedron");
  EXPECT_LT(fit.length(), 1e-6);
  EXPECT_NEAR(fit.radius, 0.1, 1e-9);
}

TEST(CapsuleFit, RefusesEmptyAndNonFinitePoints) {
  EXPECT_THROW(FitCapsule({}, "empty"), Error);
  EXPECT_THROW(FitCapsule({Eigen::Vector3d(NAN, 0, 0)}, "nan"), Error);
}

// An ASCII STL of an axis-aligned box (12 triangles) scaled by `unit`.
std::string BoxStl(const Eigen::Vector3d& size, double unit) {
  const Eigen::Vector3d h = 0.5 * size / unit;
  std::string s = "solid box\n";
  const auto v = [&](int i) {
    return Eigen::Vector3d(i & 1 ? h.x() : -h.x(), i & 2 ? h.y() : -h.y(), i & 4 ? h.z() : -h.z());
  };
  const int faces[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                            {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& f : faces) {
    s += " facet normal 0 0 0\n  outer loop\n";
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d p = v(f[k]);
      s += "   vertex " + std::to_string(p.x()) + " " + std::to_string(p.y()) + " " +
           std::to_string(p.z()) + "\n";
    }
    s += "  endloop\n endfacet\n";
  }
  return s + "endsolid box\n";
}

TEST(MeshImport, ReadsAnStlWithItsScaleAndVolume) {
  testing::TempDir dir;
  const std::string path = dir / "box.stl";
  testing::WriteText(path, BoxStl({0.2, 0.1, 0.05}, 0.001));  // written in millimetres
  const ImportedMesh mesh = ImportMesh(path, Eigen::Vector3d::Constant(0.001));
  EXPECT_EQ(mesh.vertices.size(), 8u);
  EXPECT_EQ(mesh.triangles.size(), 12u);
  EXPECT_NEAR(mesh.Volume(), 0.2 * 0.1 * 0.05, 1e-9);
  // The same file read as metres spans 200 m: refused, and the message says what to do.
  EXPECT_THAT(
      [&] {
        try {
          ImportMesh(path, Eigen::Vector3d::Ones());
        } catch (const Error& e) {
          return std::string(e.what());
        }
        return std::string();
      }(),
      HasSubstr(path + ": the mesh spans 200 m"));
}

TEST(MeshImport, BrokenFilesAreNamed) {
  testing::TempDir dir;
  const std::string garbage = dir / "garbage.stl";
  testing::WriteText(garbage, "solid x\n facet normal 0 0 0\n  outer loop\n   vertex 1 2\n");
  try {
    ImportMesh(garbage, Eigen::Vector3d::Ones());
    FAIL() << "a broken STL was read";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr(garbage));
  }
  EXPECT_THROW(ImportMesh(dir / "missing.stl", Eigen::Vector3d::Ones()), Error);
}

TEST(MeshImport, PackagePathsResolveThroughTheMapThenRosPackagePath) {
  testing::TempDir dir;
  std::filesystem::create_directories(dir / "share/my_support/meshes");
  const std::string expected = dir / "share/my_support/meshes/l1.stl";
  testing::WriteText(expected, BoxStl({1, 1, 1}, 1));
  const std::string urdf = dir / "arm.urdf";
  const std::string uri = "package://my_support/meshes/l1.stl";
  EXPECT_EQ(ResolveMeshPath(uri, urdf, {{"my_support", dir / "share/my_support"}}), expected);
  const char* previous = std::getenv("ROS_PACKAGE_PATH");
  const std::string saved = previous ? previous : "";
  ::setenv("ROS_PACKAGE_PATH", ("/nonexistent:" + (dir / "share")).c_str(), 1);
  EXPECT_EQ(ResolveMeshPath(uri, urdf, {}), expected);
  ::unsetenv("ROS_PACKAGE_PATH");
  try {
    ResolveMeshPath(uri, urdf, {});
    FAIL() << "an unknown package resolved";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr(urdf + ": mesh '" + uri + "': package 'my_support'"));
  }
  if (previous) ::setenv("ROS_PACKAGE_PATH", saved.c_str(), 1);
  // Relative to the URDF's directory, and file:// URIs.
  EXPECT_EQ(ResolveMeshPath("share/my_support/meshes/l1.stl", urdf, {}), expected);
  EXPECT_EQ(ResolveMeshPath("file://" + expected, urdf, {}), expected);
}

}  // namespace
}  // namespace bodyspace::hw
