#include "perception/object_classifier.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "io/error.h"

namespace bodyspace::perception {

namespace {

double Quantile(std::vector<double>* v, double q) {
  if (v->empty()) return 0.0;
  const auto k = static_cast<std::ptrdiff_t>(std::clamp(q, 0.0, 1.0) * (v->size() - 1) + 0.5);
  std::nth_element(v->begin(), v->begin() + k, v->end());
  return (*v)[static_cast<std::size_t>(k)];
}

}  // namespace

ClusterShape MeasureCluster(const io::Points3& points, const std::vector<int>& indices) {
  ClusterShape s;
  s.points = static_cast<int>(indices.size());
  if (indices.empty()) return s;
  // Heights first.
  std::vector<double> z;
  z.reserve(indices.size());
  for (const int i : indices) z.push_back(points(i, 2));
  std::vector<double> zs = z;
  const double z80 = Quantile(&zs, 0.8);
  std::vector<double> upper;
  for (const double zi : z) {
    if (zi >= z80) upper.push_back(zi);
  }
  s.upper_height = Quantile(&upper, 0.5);

  // Densest height, 1 mm bins smoothed over 5 mm.
  const double z_max = *std::max_element(z.begin(), z.end());
  const int bins = std::max(1, static_cast<int>(std::ceil(z_max / 0.001)) + 1);
  std::vector<double> hist(static_cast<std::size_t>(bins), 0.0);
  for (const double zi : z)
    hist[static_cast<std::size_t>(std::clamp(static_cast<int>(zi / 0.001), 0, bins - 1))] += 1.0;
  int mode = 0;
  double best = -1.0;
  const double kernel[5] = {1, 2, 3, 2, 1};
  for (int b = 0; b < bins; ++b) {
    double sum = 0.0;
    for (int k = -2; k <= 2; ++k) {
      if (b + k >= 0 && b + k < bins) sum += kernel[k + 2] * hist[static_cast<std::size_t>(b + k)];
    }
    if (sum > best) {
      best = sum;
      mode = b;
    }
  }
  const double mode_z = (mode + 0.5) * 0.001;
  double sum = 0.0;
  int count = 0;
  for (const double zi : z) {
    if (std::abs(zi - mode_z) <= 0.003) {
      sum += zi;
      ++count;
    }
  }
  s.top_height = count > 0 ? sum / count : mode_z;

  // The footprint from the top layer (within 4 mm, about two noise sigmas, of the densest top
  // or above it): walls seen at a grazing angle scatter by several millimetres sideways under
  // the sensor's lateral noise, and noise of the tray joins a cluster near its base, but a top
  // projects onto the footprint as it is.
  std::vector<int> footprint;
  for (const int i : indices) {
    if (points(i, 2) >= s.top_height - 0.004) footprint.push_back(i);
  }
  if (footprint.size() < 3) footprint = indices;
  // Millimetres for OpenCV's float geometry, relative to the first point.
  const Eigen::Vector2d origin = points.row(footprint[0]).head<2>().transpose();
  std::vector<cv::Point2f> xy;
  xy.reserve(footprint.size());
  for (const int i : footprint) {
    const Eigen::Vector2d p = 1e3 * (points.row(i).head<2>().transpose() - origin);
    xy.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  }
  double yaw = 0.0;
  if (xy.size() >= 3) {
    const cv::RotatedRect rect = cv::minAreaRect(xy);
    yaw = rect.angle * M_PI / 180.0;
    if (rect.size.height > rect.size.width) yaw += 0.5 * M_PI;
  }
  while (yaw > 0.5 * M_PI) yaw -= M_PI;
  while (yaw <= -0.5 * M_PI) yaw += M_PI;
  const Eigen::Vector2d ax(std::cos(yaw), std::sin(yaw)), ay(-std::sin(yaw), std::cos(yaw));
  std::vector<double> along, across;
  for (const int i : footprint) {
    const Eigen::Vector2d p = points.row(i).head<2>().transpose() - origin;
    along.push_back(ax.dot(p));
    across.push_back(ay.dot(p));
  }
  const double a0 = Quantile(&along, 0.005), a1 = Quantile(&along, 0.995);
  const double c0 = Quantile(&across, 0.005), c1 = Quantile(&across, 0.995);
  s.yaw = yaw;
  s.length = a1 - a0;
  s.width = c1 - c0;
  if (s.width > s.length) {
    std::swap(s.length, s.width);
    s.yaw += s.yaw > 0 ? -0.5 * M_PI : 0.5 * M_PI;
  }
  s.centre = origin + 0.5 * (a0 + a1) * ax + 0.5 * (c0 + c1) * ay;

  // The top's centroid: the highest 20 %.
  Eigen::Vector2d top_sum = Eigen::Vector2d::Zero();
  int top_n = 0;
  for (const int i : indices) {
    if (points(i, 2) >= z80) {
      top_sum += points.row(i).head<2>().transpose();
      ++top_n;
    }
  }
  s.top_centroid = top_n > 0 ? Eigen::Vector2d(top_sum / top_n) : s.centre;
  return s;
}

bool ClassifierOptions::IsValid(std::string* error) const {
  if (!(footprint_tolerance > 0.0)) {
    if (error != nullptr)
      *error =
          "footprint_tolerance = " + std::to_string(footprint_tolerance) + ": must be positive";
    return false;
  }
  if (!(elongation_tolerance > 0.0)) {
    if (error != nullptr) {
      *error =
          "elongation_tolerance = " + std::to_string(elongation_tolerance) + ": must be positive";
    }
    return false;
  }
  if (!(height_tolerance > 0.0)) {
    if (error != nullptr)
      *error = "height_tolerance = " + std::to_string(height_tolerance) + ": must be positive";
    return false;
  }
  return true;
}

double KindCost(const ClassifierOptions& options, const io::ObjectKind& kind,
                const ClusterShape& shape) {
  const bool cylinder = kind.shape == io::ShapeKind::kCylinder;
  const double length = cylinder ? kind.diameter : std::max(kind.length, kind.width);
  const double width = cylinder ? kind.diameter : std::min(kind.length, kind.width);
  const double height = cylinder ? shape.upper_height : shape.top_height;
  if (cylinder) {
    return std::max({std::max(0.0, shape.length - length) / options.elongation_tolerance,
                     std::abs(shape.width - width) / options.footprint_tolerance,
                     std::abs(height - kind.height) / options.height_tolerance});
  }
  return std::max({std::abs(shape.length - length) / options.footprint_tolerance,
                   std::abs(shape.width - width) / options.footprint_tolerance,
                   std::abs(height - kind.height) / options.height_tolerance});
}

Classification ClassifyCluster(const ClassifierOptions& options, const io::Catalogue& catalogue,
                               const ClusterShape& shape) {
  Classification c;
  for (const io::ObjectKind& kind : catalogue.kinds) {
    const double cost = KindCost(options, kind, shape);
    if (cost < c.cost) {
      c.runner_up = c.cost;
      c.cost = cost;
      c.nearest = &kind;
    } else if (cost < c.runner_up) {
      c.runner_up = cost;
    }
  }
  c.kind = c.cost <= 1.0 ? c.nearest : nullptr;
  return c;
}

}  // namespace bodyspace::perception
