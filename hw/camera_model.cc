#include "hw/camera_model.h"

#include <cmath>
#include <limits>

#include "io/error.h"

namespace bodyspace::hw {

CameraModel::CameraModel(const io::CameraDescription& description) : description_(description) {
  Require(description_.width > 0 && description_.height > 0 && description_.fx > 0 &&
              description_.fy > 0,
          "camera", "width, height, fx and fy must be positive");
}

bool CameraModel::Project(const Eigen::Vector3d& p_in_world, Eigen::Vector2d* pixel,
                          double* depth) const {
  const Eigen::Vector3d p = description_.world_from_camera.inverse() * p_in_world;
  if (p.z() <= 0.0) return false;
  if (pixel != nullptr) {
    *pixel = Eigen::Vector2d(description_.fx * p.x() / p.z() + description_.cx,
                             description_.fy * p.y() / p.z() + description_.cy);
  }
  if (depth != nullptr) *depth = p.z();
  return true;
}

io::Points3 CameraModel::DepthToWorldPoints(const cv::Mat& depth) const {
  Require(depth.type() == CV_32FC1, "depth image", "must be CV_32FC1 metres");
  Require(depth.cols == width() && depth.rows == height(), "depth image",
          "size differs from the camera's");
  io::Points3 points(static_cast<Eigen::Index>(width()) * height(), 3);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Eigen::Matrix3d r = world_from_camera().linear();
  const Eigen::Vector3d t = world_from_camera().translation();
  for (int v = 0; v < height(); ++v) {
    const float* row = depth.ptr<float>(v);
    for (int u = 0; u < width(); ++u) {
      const Eigen::Index i = static_cast<Eigen::Index>(v) * width() + u;
      const double z = row[u];
      if (std::isfinite(z) && z > 0.0) {
        points.row(i) = (t + r * (z * RayInCamera(u, v))).transpose();
      } else {
        points.row(i).setConstant(nan);
      }
    }
  }
  return points;
}

io::Points3 CameraModel::DepthToValidWorldPoints(const cv::Mat& depth) const {
  Require(depth.type() == CV_32FC1, "depth image", "must be CV_32FC1 metres");
  Require(depth.cols == width() && depth.rows == height(), "depth image",
          "size differs from the camera's");
  Eigen::Index n = 0;
  for (int v = 0; v < height(); ++v) {
    const float* row = depth.ptr<float>(v);
    for (int u = 0; u < width(); ++u) n += std::isfinite(row[u]) && row[u] > 0.0f;
  }
  io::Points3 points(n, 3);
  const Eigen::Matrix3d r = world_from_camera().linear();
  const Eigen::Vector3d t = world_from_camera().translation();
  Eigen::Index k = 0;
  for (int v = 0; v < height(); ++v) {
    const float* row = depth.ptr<float>(v);
    for (int u = 0; u < width(); ++u) {
      const double z = row[u];
      if (std::isfinite(z) && z > 0.0)
        points.row(k++) = (t + r * (z * RayInCamera(u, v))).transpose();
    }
  }
  return points;
}

}  // namespace bodyspace::hw
