#include "perception/debug_overlay.h"

#include <cmath>
#include <iomanip>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "hw/camera_model.h"

namespace bodyspace::perception {

namespace {

// A closed outline of world points, projected; points behind the camera are skipped.
std::vector<cv::Point> Project(const hw::CameraModel& camera,
                               const std::vector<Eigen::Vector3d>& world) {
  std::vector<cv::Point> px;
  for (const Eigen::Vector3d& p : world) {
    Eigen::Vector2d uv;
    if (camera.Project(p, &uv, nullptr))
      px.emplace_back(static_cast<int>(std::lround(uv.x())), static_cast<int>(std::lround(uv.y())));
  }
  return px;
}

std::vector<Eigen::Vector3d> Circle(const Eigen::Vector3d& centre, double radius, int n = 32) {
  std::vector<Eigen::Vector3d> pts;
  for (int k = 0; k < n; ++k) {
    const double a = 2.0 * M_PI * k / n;
    pts.push_back(centre + radius * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0));
  }
  return pts;
}

}  // namespace

cv::Mat DrawDetections(const io::Frame& frame, const io::Catalogue& catalogue,
                       const std::vector<Detection>& detections) {
  cv::Mat out = frame.color.clone();
  const hw::CameraModel camera(frame.camera);
  const cv::Scalar outline(255, 255, 255), text(0, 0, 0), filled(40, 200, 40), empty(40, 40, 230);
  for (const Detection& d : detections) {
    const io::ObjectKind* kind = catalogue.Find(d.object.kind);
    if (kind == nullptr) continue;
    const Eigen::Vector3d top = d.object.position + Eigen::Vector3d(0, 0, kind->height);
    std::vector<Eigen::Vector3d> shape;
    if (kind->shape == io::ShapeKind::kCylinder) {
      shape = Circle(top, 0.5 * kind->diameter);
    } else {
      const Eigen::Vector3d ax(std::cos(d.object.yaw), std::sin(d.object.yaw), 0.0);
      const Eigen::Vector3d ay(-ax.y(), ax.x(), 0.0);
      const double hl = 0.5 * kind->length, hw = 0.5 * kind->width;
      shape = {top - hl * ax - hw * ay, top + hl * ax - hw * ay, top + hl * ax + hw * ay,
               top - hl * ax + hw * ay};
    }
    const std::vector<cv::Point> poly = Project(camera, shape);
    if (poly.size() >= 2) cv::polylines(out, poly, true, outline, 1, cv::LINE_AA);
    for (const HoleObservation& h : d.holes) {
      const std::vector<cv::Point> ring = Project(camera, Circle(h.top, 0.5 * h.diameter, 20));
      if (ring.size() >= 2)
        cv::polylines(out, ring, true, h.filled ? filled : empty, 2, cv::LINE_AA);
    }
    Eigen::Vector2d uv;
    if (camera.Project(top, &uv, nullptr)) {
      std::ostringstream label;
      label << d.object.id << " " << std::fixed << std::setprecision(2)
            << d.object.confidence.value_or(0.0);
      const cv::Point at(static_cast<int>(uv.x()) + 8, static_cast<int>(uv.y()) - 8);
      cv::putText(out, label.str(), at, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(255, 255, 255), 3,
                  cv::LINE_AA);
      cv::putText(out, label.str(), at, cv::FONT_HERSHEY_SIMPLEX, 0.4, text, 1, cv::LINE_AA);
    }
  }
  return out;
}

}  // namespace bodyspace::perception
