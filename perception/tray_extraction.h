#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>

#include "io/catalogue.h"
#include "io/cell.h"
#include "io/point_cloud.h"

namespace bodyspace::perception {

// Cropping the camera's points to the tray and removing the tray's surface.
struct TrayExtractionOptions {
  double xy_margin = 0.0;  // m the crop extends beyond (> 0) or stays inside (< 0) the tray edges
  double below = 0.02;     // m below the tray surface kept for the plane fit
  // m above the tray surface kept; 0: the catalogue's tallest object (a part standing in a
  // hole included) plus 20 mm, which keeps arms hovering above the tray out.
  double above = 0.0;
  int ransac_stride = 8;            // every k-th cropped point enters RANSAC (speed)
  double ransac_threshold = 0.004;  // m, inlier distance of the plane (facts.md: 4 mm)
  int ransac_iterations = 300;
  double max_tilt = 5.0 * M_PI / 180.0;  // rad between the plane's normal and world z
  // Points count as objects beyond `sigmas` standard deviations of the tray points' distance
  // from the plane, and at least `min_height` above it.
  double sigmas = 3.5;
  double min_height = 0.002;  // m
  double max_cut = 0.012;     // m, the cut never exceeds this (very noisy input)

  bool IsValid(std::string* error) const;
};

// The fitted tray surface: a frame whose xy plane is the fitted plane and whose z is its upward
// normal, with its origin where world (x, y) = (0, 0) meets the plane.
struct TrayPlane {
  Eigen::Vector4d coefficients = Eigen::Vector4d(0, 0, 1, 0);  // a x + b y + c z + d = 0, c > 0
  Eigen::Isometry3d world_from_tray = Eigen::Isometry3d::Identity();
  int inliers = 0;
  double sigma = 0.0;       // RMS distance of the tray's points within 3 sigma of the plane (m)
  double height_cut = 0.0;  // m above the plane where objects begin
  double TiltDegrees() const;
};

struct TrayExtraction {
  TrayPlane plane;
  int input_points = 0;    // finite points given
  int cropped_points = 0;  // inside the tray volume
  io::Points3 objects;     // points above the cut, in the tray frame
};

// Crops finite world points to the tray volume, fits the tray plane with PCL's RANSAC
// (SACSegmentation, a plane perpendicular to world z within max_tilt) and returns the points
// above it in the tray frame. Throws Error when no point lies on the tray or no plane is found.
TrayExtraction ExtractObjectPoints(const TrayExtractionOptions& options,
                                   const io::TrayDescription& tray, const io::Catalogue& catalogue,
                                   const io::Points3& world_points);

// The crop height that `above` = 0 stands for.
double TallestObject(const io::Catalogue& catalogue);

}  // namespace bodyspace::perception
