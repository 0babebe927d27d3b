#include "learn/space_figures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "io/atomic_file.h"
#include "io/error.h"
#include "io/plot.h"

namespace bodyspace::learn {
namespace {

// The plot's fixed margins in io::Figure (left + right, top with a title + bottom), px.
constexpr int kMarginX = 100;
constexpr int kMarginY = 105;

// A top-view figure of `box` (x, y) at equal scale, `plot_width` px wide inside the axes.
io::Figure TopView(const Eigen::AlignedBox3d& box, const std::string& title, int plot_width) {
  Eigen::Vector2d lo = box.min().head<2>(), hi = box.max().head<2>();
  const Eigen::Vector2d pad = 0.05 * (hi - lo).cwiseMax(0.05);
  lo -= pad;
  hi += pad;
  io::FigureOptions fo;
  fo.title = title;
  fo.x_label = "x (m)";
  fo.y_label = "y (m)";
  fo.width = plot_width + kMarginX;
  fo.height =
      static_cast<int>(std::lround(plot_width * (hi.y() - lo.y()) / (hi.x() - lo.x()))) + kMarginY;
  io::Figure figure(fo);
  figure.SetXRange(lo.x(), hi.x());
  figure.SetYRange(lo.y(), hi.y());
  return figure;
}

void AddEdges(io::Figure* figure, const SpaceMap& map, io::Color color) {
  for (const SpaceEdge& e : map.edges()) {
    figure->AddSegment(map.weights()(e.a, 0), map.weights()(e.a, 1), map.weights()(e.b, 0),
                       map.weights()(e.b, 1), color, 1);
  }
}

void AddNeuronsByHeight(io::Figure* figure, const SpaceMap& map, int radius) {
  std::vector<double> x(map.num_neurons()), y(map.num_neurons());
  std::vector<io::Color> colors(map.num_neurons());
  const Eigen::AlignedBox3d box = map.Bounds();
  const double z0 = box.min().z(), dz = std::max(box.sizes().z(), 1e-6);
  for (int i = 0; i < map.num_neurons(); ++i) {
    x[i] = map.weights()(i, 0);
    y[i] = map.weights()(i, 1);
    colors[i] = io::ScaleColor((map.weights()(i, 2) - z0) / dz);
  }
  char label[96];
  std::snprintf(label, sizeof(label), "neurons, colour: z %.3f (dark) .. %.3f m", z0, z0 + dz);
  figure->AddScatter(x, y, colors, label, radius);
}

void WritePng(const cv::Mat& image, const std::string& path) {
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", image, png, {cv::IMWRITE_PNG_COMPRESSION, 9})) {
    throw Error(path + ": PNG encoding failed");
  }
  io::WriteFileAtomic(path,
                      std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

Eigen::AlignedBox3d UnionBox(const SpaceMap& a, const SpaceMap& b) {
  Eigen::AlignedBox3d box = a.Bounds();
  if (!b.empty()) box.extend(b.Bounds());
  return box;
}

}  // namespace

void SaveSpaceMapPng(const SpaceMap& map, const std::string& title, const std::string& path) {
  Require(!map.empty(), path, "no map to draw");
  io::Figure figure = TopView(map.Bounds(), title, 800);
  AddEdges(&figure, map, {150, 150, 150});
  AddNeuronsByHeight(&figure, map, 3);
  figure.SavePng(path);
}

void SaveGrowthPng(const std::vector<GrowthSnapshot>& snapshots, const SpaceMap& final_map,
                   const std::string& title, const std::string& path) {
  std::vector<const SpaceMap*> maps;
  std::vector<std::string> labels;
  for (const GrowthSnapshot& s : snapshots) {
    maps.push_back(&s.map);
    labels.push_back("t = " + std::to_string(s.signals));
  }
  if (!final_map.empty()) {
    maps.push_back(&final_map);
    labels.push_back("final");
  }
  Require(!maps.empty(), path, "no snapshot of the growth to draw");
  // Every panel at the scale of the final (largest) extent, so growth reads across panels.
  Eigen::AlignedBox3d box;
  for (const SpaceMap* m : maps) box.extend(m->Bounds());
  std::vector<cv::Mat> panels;
  for (size_t k = 0; k < maps.size(); ++k) {
    const std::string t = (k == 0 ? title + ": " : std::string()) + labels[k] + ", " +
                          std::to_string(maps[k]->num_neurons()) + " neurons";
    io::Figure figure = TopView(box, t, 380);
    AddEdges(&figure, *maps[k], {150, 150, 150});
    std::vector<double> x(maps[k]->num_neurons()), y(maps[k]->num_neurons());
    for (int i = 0; i < maps[k]->num_neurons(); ++i) {
      x[i] = maps[k]->weights()(i, 0);
      y[i] = maps[k]->weights()(i, 1);
    }
    figure.AddScatter(x, y, io::PaletteColor(0), "", 2);
    panels.push_back(figure.Render());
  }
  cv::Mat image;
  cv::hconcat(panels, image);
  WritePng(image, path);
}

void SaveSharedWorkspacePng(const SpaceMap& a, const std::string& a_name, const SpaceMap& b,
                            const std::string& b_name, const SharedWorkspace& a_in_b,
                            const SharedWorkspace& b_in_a, const std::string& path) {
  Require(!a.empty() && !b.empty(), path, "both maps are needed");
  io::Figure figure =
      TopView(UnionBox(a, b), "Peripersonal spaces of " + a_name + " and " + b_name, 800);
  const io::Color ca = io::PaletteColor(0), cb = io::PaletteColor(1);
  auto light = [](io::Color c) {
    return io::Color{static_cast<std::uint8_t>((c.r + 2 * 255) / 3),
                     static_cast<std::uint8_t>((c.g + 2 * 255) / 3),
                     static_cast<std::uint8_t>((c.b + 2 * 255) / 3)};
  };
  AddEdges(&figure, a, light(ca));
  AddEdges(&figure, b, light(cb));
  auto dark = [](io::Color c) {
    return io::Color{static_cast<std::uint8_t>(c.r / 2), static_cast<std::uint8_t>(c.g / 2),
                     static_cast<std::uint8_t>(c.b / 2)};
  };
  auto scatter = [&](const SpaceMap& m, const SharedWorkspace& shared, io::Color c,
                     const std::string& name) {
    std::vector<double> x, y, sx, sy;
    for (int i = 0; i < m.num_neurons(); ++i) {
      auto& tx = shared.Contains(i) ? sx : x;
      auto& ty = shared.Contains(i) ? sy : y;
      tx.push_back(m.weights()(i, 0));
      ty.push_back(m.weights()(i, 1));
    }
    figure.AddScatter(x, y, c, name + ": own (" + std::to_string(x.size()) + ")", 3);
    figure.AddScatter(sx, sy, dark(c), name + ": shared (" + std::to_string(shared.size()) + ")",
                      3);
  };
  scatter(a, a_in_b, ca, a_name);
  scatter(b, b_in_a, cb, b_name);
  figure.SavePng(path);
}

void SaveRewardPng(const std::vector<RewardCurve>& curves, const std::string& path) {
  io::FigureOptions fo;
  fo.title = "Default reward fields over y";
  fo.x_label = "y of the neuron (m)";
  fo.y_label = "reward R_i";
  io::Figure figure(fo);
  for (size_t c = 0; c < curves.size(); ++c) {
    const RewardCurve& curve = curves[c];
    Require(curve.map != nullptr && curve.map->num_neurons() == curve.reward.size(), path,
            "reward curve " + curve.label + " does not match its map");
    std::vector<int> order(static_cast<size_t>(curve.reward.size()));
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int i, int j) {
      return curve.map->weights()(i, 1) < curve.map->weights()(j, 1);
    });
    std::vector<double> y, r;
    for (int i : order) {
      y.push_back(curve.map->weights()(i, 1));
      r.push_back(curve.reward[i]);
    }
    figure.AddLine(y, r, io::PaletteColor(static_cast<int>(c)), curve.label, 2);
  }
  figure.SavePng(path);
}

void SaveRewardFieldsPng(const SpaceMap& map, const std::vector<RewardPanel>& panels,
                         const std::string& title, const std::string& path) {
  Require(!map.empty(), path, "no map to draw");
  Require(!panels.empty(), path, "no reward field to draw");
  // One logarithmic scale for every panel: a learnt field's peaks would otherwise flatten the
  // default field's gentle slope into one colour.
  double top = 0.0, bottom = std::numeric_limits<double>::infinity();
  for (const RewardPanel& p : panels) {
    Require(p.reward.size() == map.num_neurons(), path,
            p.label + ": " + std::to_string(p.reward.size()) + " rewards for a map of " +
                std::to_string(map.num_neurons()) + " neurons");
    top = std::max(top, p.reward.values().maxCoeff());
    for (int i = 0; i < p.reward.size(); ++i) {
      if (p.reward[i] > 0.0) bottom = std::min(bottom, p.reward[i]);
    }
  }
  if (!(bottom < top)) bottom = top * 0.5;
  auto scale = [&](double r) {
    return r > 0.0 ? std::clamp(std::log(r / bottom) / std::log(top / bottom), 0.0, 1.0) : 0.0;
  };
  // Sorted by reward so the highest neurons of a layered map are drawn last, on top.
  std::vector<cv::Mat> images;
  for (const RewardPanel& p : panels) {
    io::Figure figure = TopView(map.Bounds(), (images.empty() ? title + ": " : "") + p.label, 420);
    std::vector<int> order(map.num_neurons());
    for (int i = 0; i < map.num_neurons(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](int a, int b) { return p.reward[a] < p.reward[b]; });
    std::vector<double> x, y;
    std::vector<io::Color> colors;
    for (int i : order) {
      x.push_back(map.weights()(i, 0));
      y.push_back(map.weights()(i, 1));
      colors.push_back(io::ScaleColor(scale(p.reward[i])));
    }
    char label[128];
    std::snprintf(label, sizeof(label), "reward %.1e .. %.1e (log, one scale for all panels)",
                  bottom, top);
    figure.AddScatter(x, y, colors, label, 3);
    images.push_back(figure.Render());
  }
  cv::Mat image;
  cv::hconcat(images, image);
  WritePng(image, path);
}

void SaveValueFieldPng(const ValueField& field, const Eigen::VectorXd& values,
                       const ViaPointPath* path, const std::string& title,
                       const std::string& file) {
  const SpaceMap& map = field.map();
  Require(values.size() == map.num_neurons(), file, "values do not match the map");
  io::Figure figure = TopView(map.Bounds(), title, 800);
  AddEdges(&figure, map, {200, 200, 200});
  // Log scale: the field decays geometrically away from its source.
  const double vmax = values.maxCoeff();
  const double vmin = std::max(vmax * 1e-12, 1e-300);
  std::vector<double> x, y, ox, oy;
  std::vector<io::Color> colors;
  for (int i = 0; i < map.num_neurons(); ++i) {
    if (field.IsOccupied(i)) {
      ox.push_back(map.weights()(i, 0));
      oy.push_back(map.weights()(i, 1));
      continue;
    }
    x.push_back(map.weights()(i, 0));
    y.push_back(map.weights()(i, 1));
    const double v = std::max(values[i], vmin);
    colors.push_back(io::ScaleColor(vmax > 0 ? std::log(v / vmin) / std::log(vmax / vmin) : 0.0));
  }
  figure.AddScatter(x, y, colors, "value (log scale)", 3);
  figure.AddScatter(ox, oy, {0, 0, 0}, "occupied", 3);
  if (path != nullptr && path->via_points.rows() > 0) {
    std::vector<double> px, py;
    for (Eigen::Index k = 0; k < path->via_points.rows(); ++k) {
      px.push_back(path->via_points(k, 0));
      py.push_back(path->via_points(k, 1));
    }
    figure.AddLine(px, py, {213, 94, 0}, "via points", 3);
  }
  figure.SavePng(file);
}

}  // namespace bodyspace::learn
