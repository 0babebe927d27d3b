#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "hw/robot_model.h"
#include "io/catalogue.h"

namespace bodyspace::hw {

// An indexed triangle mesh in metres. Float vertices: the renderer (Embree) works in single
// precision, which resolves 0.1 um at the cell's scale. Triangles wind counter-clockwise seen
// from the side the surface faces (outside of solids, inside of wells).
struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> triangles;

  int AddVertex(const Eigen::Vector3d& p);
  void AddTriangle(int a, int b, int c) { triangles.emplace_back(a, b, c); }
  // a-b-c-d counter-clockwise: two triangles.
  void AddQuad(int a, int b, int c, int d);
  void Append(const TriangleMesh& other);
  void Transform(const Eigen::Isometry3d& target_from_mesh);
  // Surface area (m^2) and the axis-aligned bounds, for tests and summaries.
  double Area() const;
  Eigen::AlignedBox3d Bounds() const;
  // Every index in range and no degenerate triangle (zero area); the message names the first
  // offence.
  bool IsValid(std::string* error) const;
};

// A closed box [min, max], faces outward.
TriangleMesh MakeBoxMesh(const Eigen::Vector3d& min, const Eigen::Vector3d& max);

// A closed upright cylinder about the z axis from z0 to z1 (z0 < z1) with `segments` sides.
// A regular polygon inscribed in the circle deviates from it by r (1 - cos(pi / segments)):
// 8 um for a 7 mm radius at 64 segments, well below the camera's resolution.
TriangleMesh MakeCylinderMesh(double radius, double z0, double z1, int segments);

// A capsule around the segment a-b (a robot link's collision shape), `segments` around, with
// segments / 4 rings per hemisphere.
TriangleMesh MakeCapsuleMesh(const Capsule& capsule, int segments);

// A catalogue object in its own frame: origin at the centre of its base, z up, x along a box's
// length. Cylinders are closed; boxes with holes (stands) have every hole cut into the top face
// as a cylindrical well (wall and floor) so that the depth camera sees the wells. Throws Error
// when the holes do not fit the top face (overlapping, or reaching its edge).
TriangleMesh MakeObjectMesh(const io::ObjectKind& kind, int segments);

}  // namespace bodyspace::hw
