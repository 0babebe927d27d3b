#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core/mat.hpp>

#include "io/cell.h"
#include "io/point_cloud.h"

namespace bodyspace::hw {

// A pinhole camera without distortion (the Kinect's registered depth is rectified), OpenCV
// convention: camera x right, y down, z forward; pixel (u, v) = column, row, with integer
// coordinates at pixel centres. Depth is the z coordinate in the camera frame (not the range
// along the ray), as RGB-D sensors report it.
class CameraModel {
 public:
  explicit CameraModel(const io::CameraDescription& description);

  const io::CameraDescription& description() const { return description_; }
  int width() const { return description_.width; }
  int height() const { return description_.height; }
  const Eigen::Isometry3d& world_from_camera() const { return description_.world_from_camera; }
  Eigen::Vector3d CentreInWorld() const { return description_.world_from_camera.translation(); }

  // Direction of the ray through (u, v), camera frame, scaled so that its z is 1: a point at
  // depth d along it is d times this vector.
  Eigen::Vector3d RayInCamera(double u, double v) const {
    return Eigen::Vector3d((u - description_.cx) / description_.fx,
                           (v - description_.cy) / description_.fy, 1.0);
  }
  Eigen::Vector3d RayInWorld(double u, double v) const {
    return description_.world_from_camera.linear() * RayInCamera(u, v);
  }
  Eigen::Vector3d PointInWorld(double u, double v, double depth) const {
    return description_.world_from_camera * (depth * RayInCamera(u, v));
  }
  // Projects a world point; false when it lies behind the camera (z <= 0). The pixel may be
  // outside the image.
  bool Project(const Eigen::Vector3d& p_in_world, Eigen::Vector2d* pixel, double* depth) const;

  // The organised world-frame cloud of a depth image (CV_32FC1 metres, 0 or NaN = no data):
  // width * height rows, NaN where there is no depth.
  io::Points3 DepthToWorldPoints(const cv::Mat& depth) const;
  // The valid points only, in pixel order.
  io::Points3 DepthToValidWorldPoints(const cv::Mat& depth) const;

 private:
  io::CameraDescription description_;
};

}  // namespace bodyspace::hw
