#include "hw/mesh.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <tuple>

#include "io/error.h"

namespace bodyspace::hw {

int TriangleMesh::AddVertex(const Eigen::Vector3d& p) {
  vertices.push_back(p.cast<float>());
  return static_cast<int>(vertices.size()) - 1;
}

void TriangleMesh::AddQuad(int a, int b, int c, int d) {
  AddTriangle(a, b, c);
  AddTriangle(a, c, d);
}

void TriangleMesh::Append(const TriangleMesh& other) {
  const int offset = static_cast<int>(vertices.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  for (const auto& t : other.triangles) triangles.push_back(t + Eigen::Vector3i::Constant(offset));
}

void TriangleMesh::Transform(const Eigen::Isometry3d& target_from_mesh) {
  for (auto& v : vertices) v = (target_from_mesh * v.cast<double>()).cast<float>();
}

double TriangleMesh::Area() const {
  double area = 0.0;
  for (const auto& t : triangles) {
    const Eigen::Vector3d a = vertices[t[0]].cast<double>(), b = vertices[t[1]].cast<double>(),
                          c = vertices[t[2]].cast<double>();
    area += 0.5 * (b - a).cross(c - a).norm();
  }
  return area;
}

Eigen::AlignedBox3d TriangleMesh::Bounds() const {
  Eigen::AlignedBox3d box;
  for (const auto& v : vertices) box.extend(v.cast<double>());
  return box;
}

bool TriangleMesh::IsValid(std::string* error) const {
  const int n = static_cast<int>(vertices.size());
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    const auto& t = triangles[i];
    if (t.minCoeff() < 0 || t.maxCoeff() >= n) {
      if (error != nullptr) {
        *error = "triangle " + std::to_string(i) + " indexes a vertex outside 0.." +
                 std::to_string(n - 1);
      }
      return false;
    }
    const Eigen::Vector3d a = vertices[t[0]].cast<double>(), b = vertices[t[1]].cast<double>(),
                          c = vertices[t[2]].cast<double>();
    if ((b - a).cross(c - a).norm() < 1e-14) {
      if (error != nullptr) *error = "triangle " + std::to_string(i) + " is degenerate";
      return false;
    }
  }
  for (const auto& v : vertices) {
    if (!v.allFinite()) {
      if (error != nullptr) *error = "a vertex is not finite";
      return false;
    }
  }
  return true;
}

namespace {

// Shares vertices with identical coordinates, so neighbouring faces meet at common edges and
// Embree's watertight intersection leaves no cracks between them.
class MeshBuilder {
 public:
  int Vertex(const Eigen::Vector3d& p) {
    const Eigen::Vector3f f = p.cast<float>();
    const auto key = std::make_tuple(f.x(), f.y(), f.z());
    const auto it = index_.find(key);
    if (it != index_.end()) return it->second;
    const int i = mesh_.AddVertex(p);
    index_.emplace(key, i);
    return i;
  }
  void Triangle(int a, int b, int c) { mesh_.AddTriangle(a, b, c); }
  void Quad(int a, int b, int c, int d) { mesh_.AddQuad(a, b, c, d); }
  TriangleMesh Take() { return std::move(mesh_); }

 private:
  TriangleMesh mesh_;
  std::map<std::tuple<float, float, float>, int> index_;
};

Eigen::Vector3d OnCircle(double cx, double cy, double r, double angle, double z) {
  return {cx + r * std::cos(angle), cy + r * std::sin(angle), z};
}

// The top face of a stand over the cell [xa, xb] x [-hw, hw] at height z, with a circular hole
// of radius r centred at (hx, 0). The cell is convex and contains the hole's centre, so it is
// star-shaped from there: each circle vertex is joined to where its radial ray leaves the cell,
// and cell corners are inserted into the wedge that contains them.
void AddHoledCell(MeshBuilder* b, double xa, double xb, double hw, double z, double hx, double r,
                  int segments, std::vector<int>* circle) {
  const double two_pi = 2.0 * M_PI;
  auto exit_point = [&](double angle) {
    const double c = std::cos(angle), s = std::sin(angle);
    double t = std::numeric_limits<double>::infinity();
    if (c > 1e-12) t = std::min(t, (xb - hx) / c);
    if (c < -1e-12) t = std::min(t, (xa - hx) / c);
    if (s > 1e-12) t = std::min(t, hw / s);
    if (s < -1e-12) t = std::min(t, -hw / s);
    return Eigen::Vector3d(hx + t * c, t * s, z);
  };
  struct Corner {
    double angle;
    Eigen::Vector3d p;
  };
  std::vector<Corner> corners;
  for (const auto& q : {Eigen::Vector2d(xb, hw), Eigen::Vector2d(xa, hw), Eigen::Vector2d(xa, -hw),
                        Eigen::Vector2d(xb, -hw)}) {
    double a = std::atan2(q.y(), q.x() - hx);
    if (a < 0) a += two_pi;
    corners.push_back({a, Eigen::Vector3d(q.x(), q.y(), z)});
  }
  circle->clear();
  for (int i = 0; i < segments; ++i)
    circle->push_back(b->Vertex(OnCircle(hx, 0, r, two_pi * i / segments, z)));
  for (int i = 0; i < segments; ++i) {
    const double a0 = two_pi * i / segments, a1 = two_pi * (i + 1) / segments;
    const int c0 = (*circle)[i], c1 = (*circle)[(i + 1) % segments];
    std::vector<int> outer{b->Vertex(exit_point(a0))};
    for (const Corner& k : corners) {
      if (k.angle > a0 + 1e-12 && k.angle < a1 - 1e-12) outer.push_back(b->Vertex(k.p));
    }
    outer.push_back(b->Vertex(exit_point(a1)));
    for (std::size_t j = 0; j + 1 < outer.size(); ++j) {
      if (outer[j] != outer[j + 1]) b->Triangle(c0, outer[j], outer[j + 1]);
    }
    b->Triangle(c0, outer.back(), c1);
  }
}

}  // namespace

TriangleMesh MakeBoxMesh(const Eigen::Vector3d& min, const Eigen::Vector3d& max) {
  Require((max - min).minCoeff() > 0.0, "box mesh", "max must exceed min on every axis");
  MeshBuilder b;
  int v[8];
  for (int i = 0; i < 8; ++i) {
    v[i] = b.Vertex(Eigen::Vector3d((i & 1) ? max.x() : min.x(), (i & 2) ? max.y() : min.y(),
                                    (i & 4) ? max.z() : min.z()));
  }
  b.Quad(v[0], v[2], v[3], v[1]);  // -z
  b.Quad(v[4], v[5], v[7], v[6]);  // +z
  b.Quad(v[0], v[1], v[5], v[4]);  // -y
  b.Quad(v[2], v[6], v[7], v[3]);  // +y
  b.Quad(v[0], v[4], v[6], v[2]);  // -x
  b.Quad(v[1], v[3], v[7], v[5]);  // +x
  return b.Take();
}

TriangleMesh MakeCylinderMesh(double radius, double z0, double z1, int segments) {
  Require(radius > 0.0 && z1 > z0 && segments >= 3, "cylinder mesh",
          "needs radius > 0, z1 > z0 and at least 3 segments");
  MeshBuilder b;
  std::vector<int> bottom, top;
  for (int i = 0; i < segments; ++i) {
    const double a = 2.0 * M_PI * i / segments;
    bottom.push_back(b.Vertex(OnCircle(0, 0, radius, a, z0)));
    top.push_back(b.Vertex(OnCircle(0, 0, radius, a, z1)));
  }
  const int cb = b.Vertex({0, 0, z0}), ct = b.Vertex({0, 0, z1});
  for (int i = 0; i < segments; ++i) {
    const int j = (i + 1) % segments;
    b.Quad(bottom[i], bottom[j], top[j], top[i]);
    b.Triangle(ct, top[i], top[j]);
    b.Triangle(cb, bottom[j], bottom[i]);
  }
  return b.Take();
}

TriangleMesh MakeCapsuleMesh(const Capsule& capsule, int segments) {
  Require(capsule.radius > 0.0 && segments >= 4, "capsule mesh",
          "needs a positive radius and at least 4 segments");
  const Eigen::Vector3d axis = capsule.b - capsule.a;
  const double length = axis.norm();
  const double r = capsule.radius;
  const int rings = std::max(2, segments / 4);
  MeshBuilder b;
  // Rings from the bottom pole to the top pole in the capsule's frame (z along a -> b).
  std::vector<std::vector<int>> ring_list;
  auto add_ring = [&](double z, double ring_radius) {
    std::vector<int> ring;
    for (int i = 0; i < segments; ++i) {
      ring.push_back(b.Vertex(OnCircle(0, 0, ring_radius, 2.0 * M_PI * i / segments, z)));
    }
    ring_list.push_back(ring);
  };
  for (int j = 1; j <= rings; ++j) {
    const double phi = -0.5 * M_PI + 0.5 * M_PI * j / rings;
    add_ring(r * std::sin(phi), r * std::cos(phi));
  }
  for (int j = length > 1e-9 ? 0 : 1; j < rings; ++j) {
    const double phi = 0.5 * M_PI * j / rings;
    add_ring(length + r * std::sin(phi), r * std::cos(phi));
  }
  const int bottom_pole = b.Vertex({0, 0, -r}), top_pole = b.Vertex({0, 0, length + r});
  for (int i = 0; i < segments; ++i) {
    const int j = (i + 1) % segments;
    b.Triangle(bottom_pole, ring_list.front()[j], ring_list.front()[i]);
    b.Triangle(top_pole, ring_list.back()[i], ring_list.back()[j]);
    for (std::size_t k = 0; k + 1 < ring_list.size(); ++k) {
      b.Quad(ring_list[k][i], ring_list[k][j], ring_list[k + 1][j], ring_list[k + 1][i]);
    }
  }
  TriangleMesh mesh = b.Take();
  Eigen::Isometry3d world_from_capsule = Eigen::Isometry3d::Identity();
  if (length > 1e-9) {
    world_from_capsule.linear() =
        Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis / length)
            .toRotationMatrix();
  }
  world_from_capsule.translation() = capsule.a;
  mesh.Transform(world_from_capsule);
  return mesh;
}

TriangleMesh MakeObjectMesh(const io::ObjectKind& kind, int segments) {
  if (kind.shape == io::ShapeKind::kCylinder) {
    return MakeCylinderMesh(0.5 * kind.diameter, 0.0, kind.height, segments);
  }
  const double hl = 0.5 * kind.length, hw = 0.5 * kind.width, h = kind.height;
  Require(hl > 0 && hw > 0 && h > 0, kind.name, "box sizes must be positive");
  if (kind.holes.empty()) return MakeBoxMesh({-hl, -hw, 0.0}, {hl, hw, h});

  std::vector<io::HoleSpec> holes = kind.holes;
  std::sort(holes.begin(), holes.end(),
            [](const io::HoleSpec& a, const io::HoleSpec& b) { return a.local_x < b.local_x; });
  // The top face is cut into one cell per hole at the midpoints between neighbouring holes.
  std::vector<double> xs{-hl};
  for (std::size_t i = 0; i + 1 < holes.size(); ++i) {
    xs.push_back(0.5 * (holes[i].local_x + holes[i + 1].local_x));
  }
  xs.push_back(hl);
  constexpr double kMinWall = 2e-4;  // m of material the mesh needs around a hole
  for (std::size_t i = 0; i < holes.size(); ++i) {
    const double r = 0.5 * holes[i].diameter;
    const std::string where = kind.name + ": hole at x = " + std::to_string(holes[i].local_x);
    Require(r > 0 && holes[i].depth > 0 && holes[i].depth < h, where,
            "needs a positive diameter and a depth below the stand's height");
    Require(holes[i].local_x - r > xs[i] + kMinWall &&
                holes[i].local_x + r < xs[i + 1] - kMinWall && r < hw - kMinWall,
            where, "overlaps a neighbouring hole or the edge of the top face");
  }

  MeshBuilder b;
  // Bottom and end faces.
  const int b00 = b.Vertex({-hl, -hw, 0}), b10 = b.Vertex({hl, -hw, 0}),
            b11 = b.Vertex({hl, hw, 0}), b01 = b.Vertex({-hl, hw, 0});
  b.Quad(b00, b01, b11, b10);
  b.Quad(b00, b.Vertex({-hl, hw, 0}), b.Vertex({-hl, hw, h}), b.Vertex({-hl, -hw, h}));
  b.Quad(b10, b.Vertex({hl, -hw, h}), b.Vertex({hl, hw, h}), b11);
  // Long sides, split at the cell boundaries so that they share the top face's vertices.
  for (std::size_t i = 0; i + 1 < xs.size(); ++i) {
    const double x0 = xs[i], x1 = xs[i + 1];
    b.Quad(b.Vertex({x0, -hw, 0}), b.Vertex({x1, -hw, 0}), b.Vertex({x1, -hw, h}),
           b.Vertex({x0, -hw, h}));
    b.Quad(b.Vertex({x1, hw, 0}), b.Vertex({x0, hw, 0}), b.Vertex({x0, hw, h}),
           b.Vertex({x1, hw, h}));
  }
  // Top face with the holes, and each hole's well.
  std::vector<int> circle;
  for (std::size_t i = 0; i < holes.size(); ++i) {
    const double hx = holes[i].local_x, r = 0.5 * holes[i].diameter;
    const double floor_z = h - holes[i].depth;
    AddHoledCell(&b, xs[i], xs[i + 1], hw, h, hx, r, segments, &circle);
    std::vector<int> bottom;
    for (int k = 0; k < segments; ++k) {
      bottom.push_back(b.Vertex(OnCircle(hx, 0, r, 2.0 * M_PI * k / segments, floor_z)));
    }
    const int centre = b.Vertex({hx, 0, floor_z});
    for (int k = 0; k < segments; ++k) {
      const int j = (k + 1) % segments;
      b.Quad(bottom[k], circle[k], circle[j], bottom[j]);  // wall, facing the axis
      b.Triangle(centre, bottom[k], bottom[j]);            // floor, facing up
    }
  }
  return b.Take();
}

}  // namespace bodyspace::hw
