#include "perception/tray_extraction.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "io/error.h"
#include "perception/pcl_baseline.h"

namespace bodyspace::perception {

bool TrayExtractionOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& field, double value, const std::string& rule) {
    if (error != nullptr) *error = field + " = " + std::to_string(value) + ": " + rule;
    return false;
  };
  if (!std::isfinite(xy_margin) || std::abs(xy_margin) > 0.5) {
    return fail("xy_margin", xy_margin, "must be within +-0.5 m");
  }
  if (!(below >= 0.0 && below < 1.0)) return fail("below", below, "must be in [0, 1) m");
  if (!(above >= 0.0 && above < 2.0)) return fail("above", above, "must be in [0, 2) m (0: auto)");
  if (ransac_stride < 1) return fail("ransac_stride", ransac_stride, "must be >= 1");
  if (!(ransac_threshold > 0.0 && ransac_threshold < 0.1)) {
    return fail("ransac_threshold", ransac_threshold, "must be in (0, 0.1) m");
  }
  if (ransac_iterations < 1) return fail("ransac_iterations", ransac_iterations, "must be >= 1");
  if (!(max_tilt > 0.0 && max_tilt < 0.5 * M_PI)) {
    return fail("max_tilt", max_tilt, "must be in (0, pi/2) rad");
  }
  if (!(sigmas > 0.0)) return fail("sigmas", sigmas, "must be positive");
  if (!(min_height >= 0.0)) return fail("min_height", min_height, "must be >= 0 m");
  if (!(max_cut >= min_height)) return fail("max_cut", max_cut, "must be >= min_height");
  return true;
}

double TrayPlane::TiltDegrees() const {
  const Eigen::Vector3d n = coefficients.head<3>().normalized();
  return std::acos(std::clamp(n.z(), -1.0, 1.0)) * 180.0 / M_PI;
}

double TallestObject(const io::Catalogue& catalogue) {
  double tallest = 0.0;
  for (const io::ObjectKind& k : catalogue.kinds) {
    tallest = std::max(tallest, k.height);
    const io::ObjectKind* part = k.IsStand() ? catalogue.Find(k.accepts) : nullptr;
    if (part == nullptr) continue;
    for (const io::HoleSpec& h : k.holes)
      tallest = std::max(tallest, k.height - h.depth + part->height);
  }
  return tallest;
}

TrayExtraction ExtractObjectPoints(const TrayExtractionOptions& options,
                                   const io::TrayDescription& tray, const io::Catalogue& catalogue,
                                   const io::Points3& world_points) {
  std::string error;
  if (!options.IsValid(&error)) throw Error("tray extraction options: " + error);
  TrayExtraction out;
  const double top = options.above > 0.0 ? options.above : TallestObject(catalogue) + 0.02;
  const Eigen::Vector2d lo = tray.min_xy.array() - options.xy_margin;
  const Eigen::Vector2d hi = tray.max_xy.array() + options.xy_margin;
  std::vector<Eigen::Vector3d> cropped;
  cropped.reserve(static_cast<std::size_t>(world_points.rows()));
  for (Eigen::Index i = 0; i < world_points.rows(); ++i) {
    const Eigen::Vector3d p = world_points.row(i).transpose();
    if (!p.allFinite()) continue;
    ++out.input_points;
    if (p.x() < lo.x() || p.x() > hi.x() || p.y() < lo.y() || p.y() > hi.y()) continue;
    if (p.z() < -options.below || p.z() > top) continue;
    cropped.push_back(p);
  }
  out.cropped_points = static_cast<int>(cropped.size());
  Require(out.input_points > 0, "point cloud", "has no finite points (empty depth image?)");
  Require(
      cropped.size() >= 100, "point cloud",
      "only " + std::to_string(cropped.size()) + " of " + std::to_string(out.input_points) +
          " points lie in the tray volume: is the camera calibrated to the cell's world frame?");

  // RANSAC on a regular subsample: the tray is most of the view, so a fraction of its points
  // fixes the plane as well as all of them, at a fraction of the cost.
  CheckPclFirewall();
  std::vector<baseline::Xyz> sample;
  const std::size_t stride =
      cropped.size() / static_cast<std::size_t>(options.ransac_stride) >= 1000
          ? static_cast<std::size_t>(options.ransac_stride)
          : 1;
  for (std::size_t i = 0; i < cropped.size(); i += stride) {
    sample.push_back({static_cast<float>(cropped[i].x()), static_cast<float>(cropped[i].y()),
                      static_cast<float>(cropped[i].z())});
  }
  Eigen::Vector4d c;
  const int inliers = baseline::RansacPlane(
      sample, {options.max_tilt, options.ransac_threshold, options.ransac_iterations}, c.data());
  Require(inliers > 0, "point cloud",
          "no tray plane found within " + std::to_string(options.max_tilt * 180.0 / M_PI) +
              " deg of horizontal");
  c /= c.head<3>().norm();
  if (c.z() < 0.0) c = -c;
  TrayPlane& plane = out.plane;
  plane.coefficients = c;
  plane.inliers = inliers;

  // Refit and spread. RANSAC's plane comes from three points and PCL's refinement uses only
  // the points within the RANSAC threshold (about 2 sigma of the Kinect's noise here), which
  // leaves a tilt of up to 0.1 deg. So: least squares (PCL's centroid and covariance, the normal of
  // smallest variance) over the points within 3 sigma of the current plane, with sigma the RMS of
  // those residuals, three times, starting from a band of 3 RANSAC thresholds. (A median
  // absolute deviation would be biased: the Kinect's depth is quantised in steps of 2-3 mm,
  // comparable to its noise, so the residuals take few distinct values.)
  double band = 3.0 * options.ransac_threshold;
  std::vector<int> near;
  for (int round = 0; round < 3; ++round) {
    near.clear();
    double sum2 = 0.0;
    for (std::size_t i = 0; i < sample.size(); ++i) {
      const Eigen::Vector3d p(sample[i].x, sample[i].y, sample[i].z);
      const double r = c.head<3>().dot(p) + c.w();
      if (std::abs(r) > band) continue;
      near.push_back(static_cast<int>(i));
      sum2 += r * r;
    }
    Require(near.size() >= 3, "point cloud", "too few points on the tray plane");
    plane.sigma = std::sqrt(sum2 / static_cast<double>(near.size()));
    Eigen::Vector3d normal, centroid;
    baseline::PlaneLeastSquares(sample, near, normal.data(), centroid.data());
    if (normal.z() < 0.0) normal = -normal;
    c << normal, -normal.dot(centroid);
    band = std::max(3.0 * plane.sigma, 1e-6);
  }
  plane.coefficients = c;
  plane.height_cut = std::clamp(options.sigmas * plane.sigma, options.min_height, options.max_cut);

  const Eigen::Vector3d normal = c.head<3>();
  plane.world_from_tray.linear() =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), normal).toRotationMatrix();
  plane.world_from_tray.translation() = Eigen::Vector3d(0.0, 0.0, -c.w() / c.z());
  const Eigen::Isometry3d tray_from_world = plane.world_from_tray.inverse();

  std::vector<Eigen::Vector3d> above;
  for (const Eigen::Vector3d& p : cropped) {
    if (normal.dot(p) + c.w() > plane.height_cut) above.push_back(tray_from_world * p);
  }
  out.objects.resize(static_cast<Eigen::Index>(above.size()), 3);
  for (std::size_t i = 0; i < above.size(); ++i) {
    out.objects.row(static_cast<Eigen::Index>(i)) = above[i].transpose();
  }
  return out;
}

}  // namespace bodyspace::perception
