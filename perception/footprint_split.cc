#include "perception/footprint_split.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>

#include "io/error.h"

namespace bodyspace::perception {

bool SplitOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& field, double value, const std::string& rule) {
    if (error != nullptr) *error = field + " = " + std::to_string(value) + ": " + rule;
    return false;
  };
  if (!(cell > 1e-5 && cell < 0.02)) return fail("cell", cell, "must be in (1e-5, 0.02) m");
  if (!(min_seed_depth > 0.0)) return fail("min_seed_depth", min_seed_depth, "must be positive");
  if (!(min_prominence >= 0.0)) return fail("min_prominence", min_prominence, "must be >= 0");
  return true;
}

namespace {

struct Cores {
  int count = 0;
  cv::Mat labels;         // CV_32S components of the thresholded distance transform
  std::vector<int> kept;  // component labels that count as cores
};

// The cores of the footprint at one level of its distance transform (in cells).
Cores CoresAt(const cv::Mat& dt, float level, float min_peak, float prominence) {
  Cores c;
  const cv::Mat above = dt >= level;
  const int n = cv::connectedComponents(above, c.labels, 8, CV_32S);
  std::vector<float> peak(static_cast<std::size_t>(n), 0.0f);
  for (int v = 0; v < dt.rows; ++v) {
    const float* d = dt.ptr<float>(v);
    const int* l = c.labels.ptr<int>(v);
    for (int u = 0; u < dt.cols; ++u) {
      if (l[u] > 0)
        peak[static_cast<std::size_t>(l[u])] = std::max(peak[static_cast<std::size_t>(l[u])], d[u]);
    }
  }
  for (int k = 1; k < n; ++k) {
    if (peak[static_cast<std::size_t>(k)] >= std::max(min_peak, level + prominence))
      c.kept.push_back(k);
  }
  c.count = static_cast<int>(c.kept.size());
  return c;
}

}  // namespace

std::vector<std::vector<int>> SplitFootprint(const SplitOptions& options, const io::Points3& points,
                                             const std::vector<int>& cluster) {
  std::string error;
  if (!options.IsValid(&error)) throw Error("split options: " + error);
  if (cluster.size() < 2) return {cluster};
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e300), hi = Eigen::Vector2d::Constant(-1e300);
  for (const int i : cluster) {
    const Eigen::Vector2d p = points.row(i).head<2>().transpose();
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  constexpr int kPad = 4;
  const double cell = options.cell;
  const int w = static_cast<int>(std::ceil((hi.x() - lo.x()) / cell)) + 2 * kPad + 1;
  const int h = static_cast<int>(std::ceil((hi.y() - lo.y()) / cell)) + 2 * kPad + 1;
  if (static_cast<double>(w) * h > 2.0e7) return {cluster};  // not a tray object
  auto cell_of = [&](int i) {
    return cv::Point(static_cast<int>((points(i, 0) - lo.x()) / cell) + kPad,
                     static_cast<int>((points(i, 1) - lo.y()) / cell) + kPad);
  };
  cv::Mat mask(h, w, CV_8UC1, cv::Scalar(0));
  for (const int i : cluster) mask.at<unsigned char>(cell_of(i)) = 255;
  // Points lie a pixel pitch (about 1.7 mm) apart: grow each by one cell to close the footprint,
  // then fill what the outline encloses (wells, occluded spots).
  cv::dilate(mask, mask, cv::getStructuringElement(cv::MORPH_CROSS, cv::Size(3, 3)));
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  cv::drawContours(mask, contours, -1, cv::Scalar(255), cv::FILLED);
  cv::Mat dt;
  cv::distanceTransform(mask, dt, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  double max_dt = 0.0;
  cv::minMaxLoc(dt, nullptr, &max_dt);

  const float min_peak = static_cast<float>(options.min_seed_depth / cell);
  const float prominence = static_cast<float>(options.min_prominence / cell);
  Cores best;
  for (float level = 1.0f; level < max_dt; level += 0.5f) {
    Cores c = CoresAt(dt, level, min_peak, prominence);
    if (c.count > best.count) best = std::move(c);
  }
  if (best.count <= 1) return {cluster};

  // Every footprint cell joins its nearest core: the distance transform of the cores'
  // complement labels each cell with the connected core (zero region) nearest to it.
  cv::Mat outside(h, w, CV_8UC1, cv::Scalar(255));
  for (int v = 0; v < h; ++v) {
    const int* l = best.labels.ptr<int>(v);
    for (int u = 0; u < w; ++u) {
      if (std::find(best.kept.begin(), best.kept.end(), l[u]) != best.kept.end()) {
        outside.at<unsigned char>(v, u) = 0;
      }
    }
  }
  cv::Mat unused, nearest;
  cv::distanceTransform(outside, unused, nearest, cv::DIST_L2, cv::DIST_MASK_5,
                        cv::DIST_LABEL_CCOMP);
  std::map<int, int> piece_of_label;
  for (int v = 0; v < h; ++v) {
    const int* l = best.labels.ptr<int>(v);
    for (int u = 0; u < w; ++u) {
      const auto it = std::find(best.kept.begin(), best.kept.end(), l[u]);
      if (it != best.kept.end()) {
        piece_of_label.emplace(nearest.at<int>(v, u), static_cast<int>(it - best.kept.begin()));
      }
    }
  }
  std::vector<std::vector<int>> pieces(best.kept.size());
  for (const int i : cluster) {
    const auto it = piece_of_label.find(nearest.at<int>(cell_of(i)));
    if (it != piece_of_label.end()) pieces[static_cast<std::size_t>(it->second)].push_back(i);
  }
  pieces.erase(std::remove_if(pieces.begin(), pieces.end(),
                              [](const std::vector<int>& p) { return p.empty(); }),
               pieces.end());
  return pieces;
}

}  // namespace bodyspace::perception
