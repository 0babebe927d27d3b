#pragma once

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "io/catalogue.h"
#include "io/point_cloud.h"

namespace bodyspace::perception {

// What a cluster of object points (tray frame) looks like from above.
struct ClusterShape {
  int points = 0;
  // The footprint's oriented box: minimum-area rectangle (OpenCV) of the (x, y) of the top
  // layer (points within 4 mm of top_height or above), with its sides taken between the 0.5 and
  // 99.5 percentiles so that a stray point does not stretch it.
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // m
  double yaw = 0.0;                                  // rad of the long side, in (-pi/2, pi/2]
  double length = 0.0;                               // m, long side
  double width = 0.0;                                // m, short side
  // Heights above the tray (m): the densest 1 mm height bin refined by the mean of the points
  // within 3 mm of it (a flat top, also under a part standing in a hole), and the median of the
  // highest 20 % of the points (the top of a cylinder, whose wall spreads points over all
  // heights).
  double top_height = 0.0;
  double upper_height = 0.0;
  Eigen::Vector2d top_centroid = Eigen::Vector2d::Zero();  // (x, y) mean of the highest 20 %
};
ClusterShape MeasureCluster(const io::Points3& points_in_tray, const std::vector<int>& indices);

struct ClassifierOptions {
  double footprint_tolerance = 0.006;  // m a side may differ from the catalogue's
  double height_tolerance = 0.005;     // m the height may differ
  // m a cylinder's long side may exceed its diameter: the sensor's lateral noise scatters the
  // points of a wall seen at a grazing angle towards the camera (up to 6 mm at the tray's far
  // corners), so the side along the line of sight grows while the one across it does not.
  double elongation_tolerance = 0.012;

  bool IsValid(std::string* error) const;
};

struct Classification {
  const io::ObjectKind* kind = nullptr;     // null: no catalogue kind fits
  const io::ObjectKind* nearest = nullptr;  // the best kind, fitting or not
  // Largest deviation from the best kind in units of its tolerance (<= 1 fits), and the same
  // for the second best kind: their gap says how sure the choice is.
  double cost = std::numeric_limits<double>::infinity();
  double runner_up = std::numeric_limits<double>::infinity();
};
// The catalogue kind whose footprint (cylinders: diameter x diameter; boxes: length x width) and
// height (cylinders: upper_height; boxes: top_height) the shape matches best.
Classification ClassifyCluster(const ClassifierOptions& options, const io::Catalogue& catalogue,
                               const ClusterShape& shape);
// The cost of one kind (see Classification).
double KindCost(const ClassifierOptions& options, const io::ObjectKind& kind,
                const ClusterShape& shape);

}  // namespace bodyspace::perception
