#include "perception/footprint_split.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "io/error.h"

namespace bodyspace::perception {

bool SplitOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& field, double value, const std::string& rule) {
    if (error != nullptr) *error = field + " = " + std::to_string(value) + ": " + rule;
    return false;
  };
  if (!(cell > 1e-5 && cell < 0.02)) return fail("cell", cell, "must be in (1e-5, 0.02) m");
  if (!(splat_radius >= 0.0 && splat_radius < 0.02)) {
    return fail("splat_radius", splat_radius, "must be in [0, 0.02) m");
  }
  if (!(min_seed_depth > 0.0)) return fail("min_seed_depth", min_seed_depth, "must be positive");
  if (!(max_neck_ratio > 0.0 && max_neck_ratio < 1.0)) {
    return fail("max_neck_ratio", max_neck_ratio, "must be in (0, 1)");
  }
  return true;
}

namespace {

struct Cores {
  int count = 0;
  cv::Mat labels;         // CV_32S components of the thresholded distance transform
  std::vector<int> kept;  // component labels that count as cores
};

// The cores of the footprint at one level of its distance transform (in cells).
Cores CoresAt(const cv::Mat& dt, float level, float min_peak, float max_neck_ratio) {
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
    if (peak[static_cast<std::size_t>(k)] >= std::max(min_peak, level / max_neck_ratio)) {
      c.kept.push_back(k);
    }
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
  const int kPad = 4 + static_cast<int>(std::ceil(options.splat_radius / options.cell));
  const double cell = options.cell;
  const int w = static_cast<int>(std::ceil((hi.x() - lo.x()) / cell)) + 2 * kPad + 1;
  const int h = static_cast<int>(std::ceil((hi.y() - lo.y()) / cell)) + 2 * kPad + 1;
  if (static_cast<double>(w) * h > 2.0e7) return {cluster};  // not a tray object
  auto cell_of = [&](int i) {
    return cv::Point(static_cast<int>((points(i, 0) - lo.x()) / cell) + kPad,
                     static_cast<int>((points(i, 1) - lo.y()) / cell) + kPad);
  };
  cv::Mat mask(h, w, CV_8UC1, cv::Scalar(0));
  // Points lie a pixel pitch (about 1.7 mm) apart: each covers a small disc, which closes the
  // footprint; what the outline encloses (wells, occluded spots) is filled next.
  const int splat = static_cast<int>(std::lround(options.splat_radius / cell));
  for (const int i : cluster) {
    if (splat > 0) {
      cv::circle(mask, cell_of(i), splat, cv::Scalar(255), cv::FILLED);
    } else {
      mask.at<unsigned char>(cell_of(i)) = 255;
    }
  }
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  cv::drawContours(mask, contours, -1, cv::Scalar(255), cv::FILLED);
  cv::Mat dt;
  cv::distanceTransform(mask, dt, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  double max_dt = 0.0;
  cv::minMaxLoc(dt, nullptr, &max_dt);

  const float min_peak = static_cast<float>(options.min_seed_depth / cell);
  const float ratio = static_cast<float>(options.max_neck_ratio);
  const float step = static_cast<float>(std::max(0.5, 0.00025 / cell));  // 0.25 mm
  Cores best;
  // Fine steps near the smallest objects' necks, then 5 % steps (a stand's core is 25 mm deep).
  for (float level = step; level < max_dt; level += std::max(step, 0.05f * level)) {
    Cores c = CoresAt(dt, level, min_peak, ratio);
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

std::vector<std::vector<int>> KMeansFootprint(const io::Points3& points,
                                              const std::vector<int>& cluster, int parts) {
  if (parts < 2 || static_cast<int>(cluster.size()) < 2 * parts) return {cluster};
  cv::Mat samples(static_cast<int>(cluster.size()), 2, CV_32F);
  const Eigen::Vector2d origin = points.row(cluster[0]).head<2>().transpose();
  for (std::size_t k = 0; k < cluster.size(); ++k) {
    // Millimetres about the first point: float precision for OpenCV.
    samples.at<float>(static_cast<int>(k), 0) =
        static_cast<float>(1e3 * (points(cluster[k], 0) - origin.x()));
    samples.at<float>(static_cast<int>(k), 1) =
        static_cast<float>(1e3 * (points(cluster[k], 1) - origin.y()));
  }
  // k-means++ draws its seeds from OpenCV's global generator: fix it for repeatable results and
  // restore it afterwards.
  cv::RNG& rng = cv::theRNG();
  const std::uint64_t saved = rng.state;
  rng.state = 0x5eed5eedull;
  cv::Mat labels;
  cv::kmeans(samples, parts, labels,
             cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-3), 3,
             cv::KMEANS_PP_CENTERS);
  rng.state = saved;
  std::vector<std::vector<int>> groups(static_cast<std::size_t>(parts));
  for (std::size_t k = 0; k < cluster.size(); ++k) {
    groups[static_cast<std::size_t>(labels.at<int>(static_cast<int>(k)))].push_back(cluster[k]);
  }
  groups.erase(std::remove_if(groups.begin(), groups.end(),
                              [](const std::vector<int>& g) { return g.empty(); }),
               groups.end());
  return groups;
}

}  // namespace bodyspace::perception
