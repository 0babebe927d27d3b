#include "plan/plan_figures.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "learn/space_activity.h"
#include "learn/space_objects.h"

namespace bodyspace::plan {

namespace {
io::Color Mix(io::Color a, double t) {
  auto f = [&](std::uint8_t c) { return static_cast<std::uint8_t>(255 - t * (255 - c)); };
  return {f(a.r), f(a.g), f(a.b)};
}
void Star(io::Figure* fig, const Eigen::Vector3d& p, io::Color c, double r) {
  for (int k = 0; k < 5; ++k) {
    const double a0 = M_PI / 2 + k * 2 * M_PI / 5, a1 = a0 + 4 * M_PI / 5;
    fig->AddSegment(p.x() + r * std::cos(a0), p.y() + r * std::sin(a0), p.x() + r * std::cos(a1),
                    p.y() + r * std::sin(a1), c, 2);
  }
}
}  // namespace

io::Figure DecisionTopView(const hw::Cell& cell, const std::vector<ArmModels>& models,
                           const io::Scene& scene, const PlanResult& plan, int d) {
  const Decision& decision = plan.decisions[d];
  const SubTask& task = plan.sub_tasks[decision.sub_task];
  io::FigureOptions fo;
  fo.width = 760;
  fo.height = 820;
  fo.title = "decision " + std::to_string(d + 1) + " at " +
             std::to_string(decision.time).substr(0, 5) + " s: " + task.arm_name + " takes " +
             task.part + " -> " + (task.hole ? *task.hole : "empty area");
  fo.x_label = "world x (m)";
  fo.y_label = "world y (m)";
  io::Figure fig(fo);
  const io::TrayDescription& tray = cell.tray();
  fig.SetXRange(tray.min_xy.x() - 0.02, tray.max_xy.x() + 0.02);
  fig.SetYRange(tray.min_xy.y() - 0.02, tray.max_xy.y() + 0.02);
  fig.AddSegment(tray.min_xy.x(), tray.min_xy.y(), tray.max_xy.x(), tray.min_xy.y(), {0, 0, 0});
  fig.AddSegment(tray.max_xy.x(), tray.min_xy.y(), tray.max_xy.x(), tray.max_xy.y(), {0, 0, 0});
  fig.AddSegment(tray.max_xy.x(), tray.max_xy.y(), tray.min_xy.x(), tray.max_xy.y(), {0, 0, 0});
  fig.AddSegment(tray.min_xy.x(), tray.max_xy.y(), tray.min_xy.x(), tray.min_xy.y(), {0, 0, 0});

  // The parts still on the tray at this decision: those not taken by an earlier sub-task.
  std::set<std::string> taken;
  for (int k = 0; k < decision.sub_task; ++k) {
    if (plan.sub_tasks[k].hole) taken.insert(plan.sub_tasks[k].part);
  }
  io::Scene now;
  for (const io::SceneObject& o : scene.objects) {
    if (!taken.count(o.id)) now.objects.push_back(o);
  }
  const auto footprints = learn::FootprintsOf(now, cell.catalogue());
  const learn::Points3 centres = learn::ObjectCentres(footprints);
  const learn::ActivityField activity;
  for (std::size_t a = 0; a < models.size(); ++a) {
    const learn::SpaceMap& map = models[a].map;
    Eigen::VectorXd x = centres.rows() > 0 ? activity.Summed(map, centres)
                                           : Eigen::VectorXd::Zero(map.num_neurons());
    const double top = std::max(1e-12, x.maxCoeff());
    std::vector<double> xs, ys;
    std::vector<io::Color> colors;
    const io::Color base = io::PaletteColor(static_cast<int>(a));
    for (int i = 0; i < map.num_neurons(); ++i) {
      xs.push_back(map.weight(i).x());
      ys.push_back(map.weight(i).y());
      colors.push_back(Mix(base, 0.15 + 0.85 * x[i] / top));
    }
    fig.AddScatter(xs, ys, colors, models[a].arm + " map (activity)", 3);
  }
  for (const io::SceneObject& o : now.objects) {
    const io::ObjectKind& k = cell.catalogue().Get(o.kind);
    if (k.IsStand()) {
      const Eigen::Vector2d ax(std::cos(o.yaw), std::sin(o.yaw)), ay(-ax.y(), ax.x());
      const Eigen::Vector2d c = o.position.head<2>();
      const Eigen::Vector2d p[4] = {c + 0.5 * k.length * ax + 0.5 * k.width * ay,
                                    c - 0.5 * k.length * ax + 0.5 * k.width * ay,
                                    c - 0.5 * k.length * ax - 0.5 * k.width * ay,
                                    c + 0.5 * k.length * ax - 0.5 * k.width * ay};
      for (int e = 0; e < 4; ++e) {
        fig.AddSegment(p[e].x(), p[e].y(), p[(e + 1) % 4].x(), p[(e + 1) % 4].y(), {60, 60, 60}, 2);
      }
      for (const auto& h : io::HolesOf(o, k)) {
        fig.AddScatter({h.top.x()}, {h.top.y()},
                       h.filled ? io::Color{60, 60, 60} : io::Color{200, 200, 200}, "", 3);
      }
    } else {
      fig.AddScatter({o.position.x()}, {o.position.y()}, io::Color{90, 60, 20}, "", 5);
      fig.AddText(o.position.x() + 0.008, o.position.y() + 0.008, o.id, {90, 60, 20});
    }
  }
  std::vector<double> tx, ty;
  for (const auto& p : task.anticipated_tcp) {
    tx.push_back(p.x());
    ty.push_back(p.y());
  }
  const io::Color mine = io::PaletteColor(task.arm);
  if (!tx.empty()) fig.AddLine(tx, ty, mine, "anticipated TCP path (body model)", 2);
  Star(&fig, task.grasp_tcp, mine, 0.018);
  Star(&fig, task.release_tcp, mine, 0.018);
  for (const auto& c : decision.conflicts) {
    fig.AddSegment(c.x() - 0.012, c.y() - 0.012, c.x() + 0.012, c.y() + 0.012, {220, 0, 0}, 3);
    fig.AddSegment(c.x() - 0.012, c.y() + 0.012, c.x() + 0.012, c.y() - 0.012, {220, 0, 0}, 3);
  }
  if (!decision.conflicts.empty()) {
    fig.AddText(tray.min_xy.x() + 0.01, tray.max_xy.y() - 0.02,
                "anticipated collision: waits for " + task.waited_for, {220, 0, 0});
  }
  return fig;
}

}  // namespace bodyspace::plan
