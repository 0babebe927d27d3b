#include "hw/sim_figures.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace bodyspace::hw {
namespace {

const io::Color kGrey{170, 170, 170};
const io::Color kDark{60, 60, 60};
const io::Color kRed{213, 0, 0};

struct Outline {
  std::vector<double> x, y;
};

Outline Circle(const Eigen::Vector3d& centre, double radius, int points = 20) {
  Outline o;
  for (int i = 0; i <= points; ++i) {
    const double a = 2.0 * M_PI * i / points;
    o.x.push_back(centre.x() + radius * std::cos(a));
    o.y.push_back(centre.y() + radius * std::sin(a));
  }
  return o;
}

Outline Rectangle(const Eigen::Vector3d& centre, double yaw, double length, double width) {
  Outline o;
  const double c = std::cos(yaw), s = std::sin(yaw);
  const double corners[5][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}, {-1, -1}};
  for (const auto& k : corners) {
    const double lx = 0.5 * length * k[0], ly = 0.5 * width * k[1];
    o.x.push_back(centre.x() + c * lx - s * ly);
    o.y.push_back(centre.y() + s * lx + c * ly);
  }
  return o;
}

void DrawObjects(io::Figure* f, const io::Scene& scene, const io::Catalogue& catalogue,
                 io::Color color, int thickness, bool holes, const std::string& label) {
  bool labelled = false;
  for (const io::SceneObject& o : scene.objects) {
    const io::ObjectKind* kind = catalogue.Find(o.kind);
    if (kind == nullptr) continue;
    const std::string l = labelled ? "" : label;
    if (kind->shape == io::ShapeKind::kBox) {
      const Outline r = Rectangle(o.position, o.yaw, kind->length, kind->width);
      f->AddLine(r.x, r.y, color, l, thickness);
      if (holes) {
        for (const io::HoleInWorld& h : io::HolesOf(o, *kind)) {
          const Outline c = Circle(h.top, 0.5 * h.diameter, 12);
          f->AddLine(c.x, c.y, color, "", 1);
          if (h.filled) f->AddScatter({h.top.x()}, {h.top.y()}, color, "", 3);
        }
      }
    } else {
      const Outline c = Circle(o.position, 0.5 * kind->diameter);
      f->AddLine(c.x, c.y, color, l, thickness);
    }
    labelled = labelled || !l.empty();
  }
}

}  // namespace

io::Figure SimTopView(const Cell& cell, const io::Scene& scene, const SimulationSummary& summary) {
  // Data extent: the tray and the arms' bases, with a margin.
  const io::TrayDescription& tray = cell.tray();
  double x0 = tray.min_xy.x(), x1 = tray.max_xy.x(), y0 = tray.min_xy.y(), y1 = tray.max_xy.y();
  for (const Arm& arm : cell.true_arms()) {
    const Eigen::Vector3d b = arm.world_from_base.translation();
    x0 = std::min(x0, b.x()), x1 = std::max(x1, b.x());
    y0 = std::min(y0, b.y()), y1 = std::max(y1, b.y());
  }
  x0 -= 0.1, x1 += 0.1, y0 -= 0.1, y1 += 0.1;
  // Equal scale: the plot area is the figure minus fixed margins (io::Figure's layout).
  const int plot_width = 640;
  const int plot_height = static_cast<int>(std::lround(plot_width * (y1 - y0) / (x1 - x0)));
  io::FigureOptions options;
  options.width = plot_width + 100;
  options.height = plot_height + 105;
  options.title =
      "Cell simulation: top view (" + std::string(io::SimVerdictName(summary.report.verdict)) + ")";
  options.x_label = "world x (m)";
  options.y_label = "world y (m)";
  io::Figure f(options);
  f.SetXRange(x0, x1);
  f.SetYRange(y0, y1);

  f.AddLine({tray.min_xy.x(), tray.max_xy.x(), tray.max_xy.x(), tray.min_xy.x(), tray.min_xy.x()},
            {tray.min_xy.y(), tray.min_xy.y(), tray.max_xy.y(), tray.max_xy.y(), tray.min_xy.y()},
            kDark, "tray", 1);
  DrawObjects(&f, scene, cell.catalogue(), kGrey, 1, false, "objects at the start");
  DrawObjects(&f, summary.final_scene, cell.catalogue(), kDark, 2, true, "objects at the end");
  for (std::size_t a = 0; a < summary.tcp_traces.size(); ++a) {
    std::vector<double> x, y;
    for (const Eigen::Vector3d& p : summary.tcp_traces[a]) x.push_back(p.x()), y.push_back(p.y());
    const io::Color color = io::PaletteColor(static_cast<int>(a));
    f.AddLine(x, y, color, summary.trace_arms[a] + " TCP", 2);
  }
  for (std::size_t a = 0; a < cell.arms().size(); ++a) {
    const Eigen::Vector3d b = cell.true_arms()[a].world_from_base.translation();
    f.AddScatter({b.x()}, {b.y()}, io::PaletteColor(static_cast<int>(a)), "", 7);
    f.AddText(b.x() + 0.03, b.y(), cell.arms()[a].name() + " base", kDark);
  }
  std::vector<double> vx, vy;
  for (const io::SimViolation& v : summary.report.violations) {
    if (v.kind == io::ViolationKind::kDeadlock || v.kind == io::ViolationKind::kMismatch) continue;
    vx.push_back(v.where.x());
    vy.push_back(v.where.y());
  }
  if (!vx.empty()) f.AddScatter(vx, vy, kRed, "violations", 5);
  return f;
}

io::Figure SimGantt(const SimulationSummary& summary) {
  const auto& arms = summary.report.arms;
  io::FigureOptions options;
  options.width = 1000;
  options.height = 160 + 70 * static_cast<int>(std::max<std::size_t>(arms.size(), 1));
  options.title =
      "Executed steps per arm (" + std::string(io::SimVerdictName(summary.report.verdict)) + ")";
  options.x_label = "time (s)";
  io::Figure f(options);
  const double end = std::max(summary.report.makespan, 1e-3);
  f.SetXRange(0.0, end * 1.02);
  f.SetYRange(-0.8, static_cast<double>(arms.size()) + 0.9);
  struct Style {
    const char* type;
    io::Color color;
  };
  const Style styles[] = {{"move", io::PaletteColor(0)},
                          {"grasp", io::PaletteColor(2)},
                          {"release", io::PaletteColor(1)},
                          {"wait", io::Color{205, 205, 205}}};
  std::vector<bool> labelled(4, false);
  for (std::size_t a = 0; a < arms.size(); ++a) {
    // The first arm on top.
    const double row = static_cast<double>(arms.size() - 1 - a);
    for (const io::SimStepRecord& s : arms[a].steps) {
      for (int k = 0; k < 4; ++k) {
        if (s.type != styles[k].type) continue;
        // Zero-length steps (a wait that is already satisfied) stay visible as a sliver.
        const double stop = std::max(s.end, s.start + end * 1e-3);
        f.AddRect(s.start, row - 0.3, stop, row + 0.3, styles[k].color,
                  labelled[k] ? "" : styles[k].type);
        labelled[k] = true;
        if (!s.ok) f.AddRect(s.start, row + 0.3, stop, row + 0.4, kRed);
      }
    }
    f.AddText(0.0, row + 0.5, arms[a].name, kDark);
  }
  bool first = true;
  for (const io::SimViolation& v : summary.report.violations) {
    f.AddVerticalLine(v.time, kRed, first ? "violation" : "");
    first = false;
  }
  return f;
}

}  // namespace bodyspace::hw
