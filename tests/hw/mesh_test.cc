#include "hw/mesh.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <utility>

#include "hw/mesh_scene.h"
#include "io/catalogue.h"
#include "io/error.h"

namespace bodyspace::hw {
namespace {

// Every undirected edge of a closed, consistently wound surface is used by exactly two
// triangles, once in each direction.
bool IsClosedAndOriented(const TriangleMesh& mesh, std::string* why) {
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
  }
  for (const auto& [edge, count] : directed) {
    const auto back = directed.find({edge.second, edge.first});
    if (count != 1 || back == directed.end() || back->second != 1) {
      *why = "edge " + std::to_string(edge.first) + "-" + std::to_string(edge.second) + " used " +
             std::to_string(count) + " times, reverse " +
             std::to_string(back == directed.end() ? 0 : back->second);
      return false;
    }
  }
  return true;
}

// Signed volume by the divergence theorem: positive when the faces wind outwards.
double Volume(const TriangleMesh& mesh) {
  double v = 0.0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>(),
                          b = mesh.vertices[t[1]].cast<double>(),
                          c = mesh.vertices[t[2]].cast<double>();
    v += a.dot(b.cross(c)) / 6.0;
  }
  return v;
}

TEST(Mesh, BoxIsClosedWithTheRightAreaAndVolume) {
  const TriangleMesh box = MakeBoxMesh({0, 0, 0}, {0.1, 0.2, 0.3});
  std::string why;
  EXPECT_TRUE(box.IsValid(&why)) << why;
  EXPECT_TRUE(IsClosedAndOriented(box, &why)) << why;
  // Vertices are stored as float: 1e-7 relative.
  EXPECT_NEAR(box.Area(), 2 * (0.02 + 0.06 + 0.03), 1e-7);
  EXPECT_NEAR(Volume(box), 0.006, 1e-8);
}

TEST(Mesh, CylinderApproachesTheCircleWithSegments) {
  const double r = 0.007, h = 0.051;
  const TriangleMesh c = MakeCylinderMesh(r, 0.0, h, 64);
  std::string why;
  EXPECT_TRUE(IsClosedAndOriented(c, &why)) << why;
  // An inscribed 64-gon: area and volume within 0.2 % of the true cylinder's.
  EXPECT_NEAR(Volume(c), M_PI * r * r * h, 2e-3 * M_PI * r * r * h);
  EXPECT_NEAR(c.Area(), 2 * M_PI * r * h + 2 * M_PI * r * r, 2e-3 * c.Area());
  const Eigen::AlignedBox3d b = c.Bounds();
  EXPECT_NEAR(b.max().x(), r, 1e-7);
  EXPECT_NEAR(b.max().z(), h, 1e-7);
}

TEST(Mesh, StandHasItsHolesCutAsClosedWells) {
  const io::Catalogue catalogue = io::DefaultCatalogue();
  for (const char* name : {"stand-3x14", "stand-4x10"}) {
    const io::ObjectKind& kind = catalogue.Get(name);
    const TriangleMesh m = MakeObjectMesh(kind, 64);
    std::string why;
    EXPECT_TRUE(m.IsValid(&why)) << name << ": " << why;
    EXPECT_TRUE(IsClosedAndOriented(m, &why)) << name << ": " << why;
    // The solid minus the wells (64-gon cross-sections).
    double wells = 0.0, walls = 0.0;
    const double polygon = 0.5 * 64 * std::sin(2 * M_PI / 64);  // area of a unit-radius 64-gon
    for (const auto& h : kind.holes) {
      const double r = 0.5 * h.diameter;
      wells += polygon * r * r * h.depth;
      walls += 64 * 2 * r * std::sin(M_PI / 64) * h.depth;
    }
    const double box = kind.length * kind.width * kind.height;
    EXPECT_NEAR(Volume(m), box - wells, 1e-9) << name;
    const double box_area =
        2 * (kind.length * kind.width + kind.length * kind.height + kind.width * kind.height);
    EXPECT_NEAR(m.Area(), box_area + walls, 1e-8) << name;
  }
}

TEST(Mesh, CapsuleIsClosed) {
  Capsule c;
  c.a = Eigen::Vector3d(0.1, 0.2, 0.3);
  c.b = Eigen::Vector3d(0.3, 0.1, 0.5);
  c.radius = 0.05;
  const TriangleMesh m = MakeCapsuleMesh(c, 32);
  std::string why;
  EXPECT_TRUE(IsClosedAndOriented(m, &why)) << why;
  const double len = (c.b - c.a).norm();
  const double exact = M_PI * c.radius * c.radius * len + 4.0 / 3.0 * M_PI * std::pow(c.radius, 3);
  EXPECT_NEAR(Volume(m), exact, 0.03 * exact);
  c.b = c.a;  // a sphere
  EXPECT_TRUE(IsClosedAndOriented(MakeCapsuleMesh(c, 32), &why)) << why;
}

TEST(Mesh, OverlappingHolesAreRejected) {
  io::ObjectKind kind = io::DefaultCatalogue().Get("stand-3x14");
  kind.holes[1].local_x = kind.holes[0].local_x + 0.010;  // 10 mm apart, 15 mm wide
  EXPECT_THROW(MakeObjectMesh(kind, 32), Error);
  kind = io::DefaultCatalogue().Get("stand-3x14");
  kind.holes[0].diameter = kind.width;  // reaches the sides
  EXPECT_THROW(MakeObjectMesh(kind, 32), Error);
}

TEST(MeshScene, FilledHolesGetAPartStandingOnTheirFloor) {
  io::CellDescription cell;
  cell.catalogue = io::DefaultCatalogue();
  io::Scene scene;
  io::SceneObject stand;
  stand.id = "stand1";
  stand.kind = "stand-3x14";
  stand.position = Eigen::Vector3d(0.1, 0.0, 0.0);
  stand.filled = {"stand1/h3"};
  scene.objects.push_back(stand);
  const auto parts = BuildSceneParts(cell, scene, {});
  ASSERT_EQ(parts.size(), 4u);  // floor, tray, stand, inserted fuse
  EXPECT_EQ(parts[3].surface, SurfaceKind::kInsertedPart);
  EXPECT_EQ(parts[3].name, "stand1/h3");
  const Eigen::AlignedBox3d b = parts[3].mesh.Bounds();
  // h3 at local x = +45 mm; the floor is 25 mm below the 40 mm top; the fuse is 51 mm tall.
  EXPECT_NEAR(b.center().x(), 0.145, 1e-6);
  EXPECT_NEAR(b.min().z(), 0.015, 1e-6);
  EXPECT_NEAR(b.max().z(), 0.066, 1e-6);
}

}  // namespace
}  // namespace bodyspace::hw
