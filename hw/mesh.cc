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

// One cell of a stand's top face: [xa, xb] x [-hw, hw] around a hole of radius r at (hx, 0).
struct TopCell {
  double xa, xb, hw, hx, r;
};

// Where the ray from the hole's centre at `angle` leaves the cell. The coordinate on the edge it
// crosses is set exactly, so that the neighbouring cell and the side walls, which look for
// points on that edge by equality, find it.
Eigen::Vector2d ExitPoint(const TopCell& c, double angle) {
  const double co = std::cos(angle), si = std::sin(angle);
  double t = std::numeric_limits<double>::infinity();
  int edge = -1;
  auto consider = [&](double candidate, int which) {
    if (candidate < t) {
      t = candidate;
      edge = which;
    }
  };
  if (co > 1e-12) consider((c.xb - c.hx) / co, 0);
  if (co < -1e-12) consider((c.xa - c.hx) / co, 1);
  if (si > 1e-12) consider(c.hw / si, 2);
  if (si < -1e-12) consider(-c.hw / si, 3);
  // The free coordinate goes onto a 1 nm grid: a neighbour's ray along the same line (sin(pi) is
  // 1e-16, not 0) must give the same vertex, not one 1e-18 m away that no face shares.
  const auto snap = [](double v) { return std::round(v * 1e9) * 1e-9; };
  Eigen::Vector2d p(snap(c.hx + t * co), snap(t * si));
  if (edge == 0) p.x() = c.xb;
  if (edge == 1) p.x() = c.xa;
  if (edge == 2) p.y() = c.hw;
  if (edge == 3) p.y() = -c.hw;
  return p;
}

std::vector<Eigen::Vector2d> ExitPoints(const TopCell& c, int segments) {
  std::vector<Eigen::Vector2d> points;
  for (int i = 0; i < segments; ++i) points.push_back(ExitPoint(c, 2.0 * M_PI * i / segments));
  return points;
}

// The top face of one cell at height z, with its hole. The cell is convex and contains the
// hole's centre, so it is star-shaped from there: each circle vertex is joined to where its
// radial ray leaves the cell, and every other point on the cell's border (its corners, and the
// neighbours' exit points on a shared edge, which would otherwise be T-junctions) is inserted
// into the wedge that contains it.
void AddHoledCell(MeshBuilder* b, const TopCell& cell, double z, int segments,
                  const std::vector<Eigen::Vector2d>& border_points, std::vector<int>* circle) {
  const double two_pi = 2.0 * M_PI;
  struct Border {
    double angle;
    Eigen::Vector2d p;
  };
  std::vector<Border> border;
  for (const Eigen::Vector2d& q : border_points) {
    double a = std::atan2(q.y(), q.x() - cell.hx);
    if (a < 0) a += two_pi;
    border.push_back({a, q});
  }
  std::sort(border.begin(), border.end(),
            [](const Border& l, const Border& r) { return l.angle < r.angle; });
  auto at = [&](const Eigen::Vector2d& q) { return b->Vertex(Eigen::Vector3d(q.x(), q.y(), z)); };
  circle->clear();
  for (int i = 0; i < segments; ++i)
    circle->push_back(b->Vertex(OnCircle(cell.hx, 0, cell.r, two_pi * i / segments, z)));
  for (int i = 0; i < segments; ++i) {
    const double a0 = two_pi * i / segments, a1 = two_pi * (i + 1) / segments;
    const int c0 = (*circle)[i], c1 = (*circle)[(i + 1) % segments];
    std::vector<int> outer{at(ExitPoint(cell, a0))};
    for (const Border& k : border) {
      if (k.angle > a0 + 1e-12 && k.angle < a1 - 1e-12) {
        const int v = at(k.p);
        if (v != outer.back()) outer.push_back(v);
      }
    }
    // The last wedge ends where the first begins: the same angle, not 2 pi, so that the same
    // vertex comes out.
    const int last = at(ExitPoint(cell, two_pi * ((i + 1) % segments) / segments));
    if (last != outer.back()) outer.push_back(last);
    for (std::size_t j = 0; j + 1 < outer.size(); ++j) b->Triangle(c0, outer[j], outer[j + 1]);
    b->Triangle(c0, outer.back(), c1);
  }
}

// A vertical wall from the bottom edge a-b (z = 0) up to the top face's border points on that
// edge, ordered from above b to above a; a -> b -> top is counter-clockwise seen from outside.
// A fan from a: a is below the top points, so no triangle is degenerate.
void AddSideWall(MeshBuilder* b, const Eigen::Vector3d& a, const Eigen::Vector3d& bottom_b,
                 const std::vector<Eigen::Vector3d>& top_from_b_to_a) {
  const int va = b->Vertex(a), vb = b->Vertex(bottom_b);
  int previous = vb;
  for (const Eigen::Vector3d& t : top_from_b_to_a) {
    const int vt = b->Vertex(t);
    if (vt == previous) continue;
    b->Triangle(va, previous, vt);
    previous = vt;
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

  std::vector<TopCell> cells;
  std::vector<std::vector<Eigen::Vector2d>> exits;
  for (std::size_t i = 0; i < holes.size(); ++i) {
    cells.push_back({xs[i], xs[i + 1], hw, holes[i].local_x, 0.5 * holes[i].diameter});
    exits.push_back(ExitPoints(cells.back(), segments));
  }
  MeshBuilder b;
  std::vector<Eigen::Vector2d> top_border;  // every top-face vertex on the outline
  std::vector<int> circle;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const TopCell& c = cells[i];
    std::vector<Eigen::Vector2d> border{
        {c.xb, c.hw}, {c.xa, c.hw}, {c.xa, -c.hw}, {c.xb, -c.hw}};
    if (i > 0) {
      for (const auto& p : exits[i - 1]) {
        if (p.x() == c.xa) border.push_back(p);
      }
    }
    if (i + 1 < cells.size()) {
      for (const auto& p : exits[i + 1]) {
        if (p.x() == c.xb) border.push_back(p);
      }
    }
    top_border.insert(top_border.end(), border.begin(), border.end());
    top_border.insert(top_border.end(), exits[i].begin(), exits[i].end());
    AddHoledCell(&b, c, h, segments, border, &circle);
    const double floor_z = h - holes[i].depth;
    std::vector<int> bottom;
    for (int k = 0; k < segments; ++k) {
      bottom.push_back(b.Vertex(OnCircle(c.hx, 0, c.r, 2.0 * M_PI * k / segments, floor_z)));
    }
    const int centre = b.Vertex({c.hx, 0, floor_z});
    for (int k = 0; k < segments; ++k) {
      const int j = (k + 1) % segments;
      b.Quad(bottom[k], circle[k], circle[j], bottom[j]);  // wall, facing the axis
      b.Triangle(centre, bottom[k], bottom[j]);            // floor, facing up
    }
  }
  // The walls take every top-face vertex on their upper edge, so that they close the top face.
  auto on_edge = [&](auto keep, auto order) {
    std::vector<Eigen::Vector2d> points;
    for (const auto& p : top_border) {
      if (keep(p)) points.push_back(p);
    }
    std::sort(points.begin(), points.end(), order);
    std::vector<Eigen::Vector3d> top;
    for (const auto& p : points) top.emplace_back(p.x(), p.y(), h);
    return top;
  };
  const auto x_up = [](const auto& l, const auto& r) { return l.x() < r.x(); };
  const auto x_down = [](const auto& l, const auto& r) { return l.x() > r.x(); };
  const auto y_up = [](const auto& l, const auto& r) { return l.y() < r.y(); };
  const auto y_down = [](const auto& l, const auto& r) { return l.y() > r.y(); };
  AddSideWall(&b, {-hl, -hw, 0}, {hl, -hw, 0},
              on_edge([&](const auto& p) { return p.y() == -hw; }, x_down));
  AddSideWall(&b, {hl, hw, 0}, {-hl, hw, 0},
              on_edge([&](const auto& p) { return p.y() == hw; }, x_up));
  AddSideWall(&b, {-hl, hw, 0}, {-hl, -hw, 0},
              on_edge([&](const auto& p) { return p.x() == -hl; }, y_up));
  AddSideWall(&b, {hl, -hw, 0}, {hl, hw, 0},
              on_edge([&](const auto& p) { return p.x() == hl; }, y_down));
  b.Quad(b.Vertex({-hl, -hw, 0}), b.Vertex({-hl, hw, 0}), b.Vertex({hl, hw, 0}),
         b.Vertex({hl, -hw, 0}));
  return b.Take();
}

}  // namespace bodyspace::hw
