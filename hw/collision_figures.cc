#include "hw/collision_figures.h"

#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "hw/mesh_import.h"
#include "io/atomic_file.h"
#include "io/error.h"
#include "io/plot.h"

namespace bodyspace::hw {
namespace {

// The outline of a capsule of radius r around the segment (0, 0)-(length, 0) of a view.
void AddCapsuleOutline(io::Figure* f, double length, double r, io::Color color) {
  std::vector<double> x, y;
  for (int k = 0; k <= 24; ++k) {  // the far cap, then the near one
    const double t = -M_PI / 2 + M_PI * k / 24;
    x.push_back(length + r * std::cos(t));
    y.push_back(r * std::sin(t));
  }
  for (int k = 0; k <= 24; ++k) {
    const double t = M_PI / 2 + M_PI * k / 24;
    x.push_back(r * std::cos(t));
    y.push_back(r * std::sin(t));
  }
  x.push_back(x.front());
  y.push_back(y.front());
  f->AddLine(x, y, color, "capsule", 2);
}

}  // namespace

bool DrawMeshCapsuleFits(const RobotModel& model, const std::string& png_path) {
  if (model.mesh_fits().empty()) return false;
  std::vector<cv::Mat> rows;
  for (const MeshCapsuleFit& fit : model.mesh_fits()) {
    const LinkCapsule& capsule = model.capsules().at(fit.capsule);
    const ImportedMesh mesh = ImportMesh(fit.mesh, fit.scale);
    // A frame along the capsule: u its axis from a, v and w across it.
    Eigen::Vector3d u = capsule.b - capsule.a;
    const double length = u.norm();
    u = length > 1e-12 ? Eigen::Vector3d(u / length) : Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d helper =
        std::abs(u.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    const Eigen::Vector3d v = u.cross(helper).normalized();
    const Eigen::Vector3d w = u.cross(v);
    std::vector<double> pu, pv, pw;
    for (const Eigen::Vector3d& p : mesh.vertices) {
      const Eigen::Vector3d d = fit.frame_from_mesh * p - capsule.a;
      pu.push_back(d.dot(u));
      pv.push_back(d.dot(v));
      pw.push_back(d.dot(w));
    }
    char title[256];
    std::snprintf(title, sizeof(title),
                  "%s (%s): r %.0f mm, length %.0f mm, volume %.2fx the mesh's", fit.name.c_str(),
                  fit.link.c_str(), capsule.radius * 1e3, length * 1e3,
                  fit.mesh_volume > 0 ? fit.capsule_volume / fit.mesh_volume : 0.0);
    const double r = capsule.radius;
    std::vector<cv::Mat> panels;
    for (int view = 0; view < 2; ++view) {
      io::FigureOptions o;
      // Square panels with equal spans on both axes keep the capsule's true shape.
      o.width = 440;
      o.height = 440;
      o.title = view == 0 ? fit.name : std::string(title);
      o.x_label = view == 0 ? "along the axis (m)" : "across, end-on (m)";
      io::Figure f(o);
      const double span = std::max(length + 2 * r, 2 * r) * 0.6 + 0.01;
      if (view == 0) {
        f.AddScatter(pu, pv, io::Color{150, 150, 150}, "mesh vertices", 1);
        AddCapsuleOutline(&f, length, r, io::PaletteColor(1));
        f.SetXRange(0.5 * length - span, 0.5 * length + span);
        f.SetYRange(-span, span);
      } else {
        f.AddScatter(pv, pw, io::Color{150, 150, 150}, "mesh vertices", 1);
        std::vector<double> cx, cy;
        for (int k = 0; k <= 48; ++k) {
          cx.push_back(r * std::cos(2 * M_PI * k / 48));
          cy.push_back(r * std::sin(2 * M_PI * k / 48));
        }
        f.AddLine(cx, cy, io::PaletteColor(1), "capsule", 2);
        f.SetXRange(-1.3 * r - 0.01, 1.3 * r + 0.01);
        f.SetYRange(-1.3 * r - 0.01, 1.3 * r + 0.01);
      }
      panels.push_back(f.Render());
    }
    cv::Mat row;
    cv::hconcat(panels, row);
    rows.push_back(row);
  }
  cv::Mat image;
  cv::vconcat(rows, image);
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", image, png)) throw Error(png_path + ": PNG encoding failed");
  io::WriteFileAtomic(png_path,
                      std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
  return true;
}

}  // namespace bodyspace::hw
