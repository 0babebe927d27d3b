#pragma once

#include <memory>
#include <string>
#include <vector>

#include "io/cell.h"
#include "io/frame_format.h"
#include "io/point_cloud.h"
#include "io/scene.h"
#include "perception/footprint_split.h"
#include "perception/hole_state.h"
#include "perception/object_classifier.h"
#include "perception/object_clusters.h"
#include "perception/pose_refinement.h"
#include "perception/tray_extraction.h"

namespace bodyspace::perception {

// How a detection's pose uncertainty is stated (io::PoseUncertainty): the fit's covariance
// (PoseFitUncertainty) with floors, turned into bounds that hold 99 % of objects. The scales
// are calibrated over rendered scenes by bodyspace-bench-perception (its "calibration" table:
// the share of objects within the stated bounds, and the scale that would give 99 %).
struct UncertaintyOptions {
  // Stated bound = scale x the fit's own 99 % bound: sqrt(chi^2_2(0.99)) = 3.035 sigma along
  // the covariance's worst axis for (x, y), 2.576 sigma for yaw. The scales were measured at
  // two noise levels of the points, told by the tray plane's residual (PlaneFit::sigma): one
  // Kinect frame (high_noise_sigma) and five fused (low_noise_sigma); between them they are
  // interpolated, beyond them held. Fusing frames cuts the noise the fit sees in its residuals
  // more than the errors it does not see (edges, quantisation), hence two points.
  double low_noise_sigma = 0.00097;   // m
  double high_noise_sigma = 0.00192;  // m
  double cylinder_scale_low = 0.75, cylinder_scale_high = 1.25;
  double box_scale_low = 1.15, box_scale_high = 1.5;
  double yaw_scale_low = 1.7, yaw_scale_high = 2.1;
  // Floors on the sigmas for what the fit cannot see (the model's spacing, the plane's tilt).
  double min_sigma_xy = 0.0001;   // m
  double min_sigma_yaw = 0.0002;  // rad
  // A cylinder whose top shows fewer points than its full disc would from the camera (shadowed,
  // occluded, cut by the crop) has a disc mean pulled toward the part seen: its bound grows by
  // this many radii times the share of the disc not seen.
  double partial_top_bias = 1.0;
  // Seen shares above this count as a whole top (the pixel grid's own scatter of the count).
  double full_top_share = 0.8;
  // The bound (m, rad) stated when the fit could not say anything (too few constraining
  // points): large enough that nothing is planned on it.
  double unknown_bound_xy = 0.01;
  double unknown_bound_yaw = 0.1;

  bool IsValid(std::string* error) const;
};

// The detection pipeline from the camera's points to a scene: crop to the tray, remove its
// plane, cluster, split touching objects, classify, fit poses, read the holes.
struct PerceptionOptions {
  TrayExtractionOptions tray;
  ClusterOptions clusters;
  SplitOptions split;
  ClassifierOptions classifier;
  PoseRefinementOptions pose;
  HoleStateOptions holes;
  UncertaintyOptions uncertainty;
  // Two detections whose footprints overlap are pushed apart (solid objects do not
  // interpenetrate) by at most this much each (m); beyond it the less confident one is dropped.
  double max_separation_push = 0.003;
  // A cluster no kind explains and whose footprint shows no neck is tried as 2 .. this many
  // touching objects of similar size (k-means of its footprint).
  int max_kmeans_parts = 4;
  // A detection whose fitted model explains less than this share of its cluster's points is
  // tried as several touching objects.
  double resplit_inlier_share = 0.6;

  bool IsValid(std::string* error) const;
};

// One detected object with what led to it.
struct Detection {
  io::SceneObject object;  // world frame; confidence and filled holes set
  int points = 0;          // of its cluster
  ClusterShape shape;      // tray frame
  Classification classification;
  PoseFit fit;                         // tray frame
  std::vector<HoleObservation> holes;  // stands; tops in the world frame
  // Cylinders: top points seen over those a full disc gives from the camera (1: all of it).
  double top_share = 1.0;
  // The stated bounds before calibration (scales 1), for the calibration bench.
  double raw_bound_xy = 0.0;   // m
  double raw_bound_yaw = 0.0;  // rad
};

enum class PerceptionStatus { kSuccess, kInvalidOptions };
const char* ToString(PerceptionStatus status);

struct PerceptionSummary {
  PerceptionStatus status = PerceptionStatus::kInvalidOptions;
  std::string message;
  int frames = 1;          // depth frames fused into the points (set by the caller)
  int input_points = 0;    // finite points given
  int cropped_points = 0;  // in the tray volume
  int tray_inliers = 0;    // of the RANSAC sample
  int object_points = 0;   // above the height cut
  double plane_tilt_deg = 0.0;
  double plane_sigma = 0.0;  // m
  double height_cut = 0.0;   // m
  int clusters = 0;
  int split_clusters = 0;  // clusters split into several objects
  int unexplained = 0;     // clusters (or pieces) no catalogue kind fits, or dropped overlaps
  int absorbed = 0;        // small clusters explained as parts standing in detected holes
  int objects = 0;
  int stands = 0;
  int parts = 0;  // loose parts (fuses)
  int holes = 0;
  int filled_holes = 0;
  // One line per cluster (or piece) left unexplained and per dropped detection: where, its
  // shape and the nearest kind.
  std::vector<std::string> notes;
  double extract_time = 0.0;  // s, crop and plane
  double cluster_time = 0.0;  // s, clustering, splitting, classification
  double pose_time = 0.0;     // s, ICP and holes
  double total_time = 0.0;    // s

  bool IsSuccess() const { return status == PerceptionStatus::kSuccess; }
  std::string BriefReport() const;
  std::string FullReport() const;
};

// Holds the model clouds (built once per catalogue) so that many frames can be perceived
// cheaply. Immutable after construction.
class Perceiver {
 public:
  // Throws Error when the options are invalid.
  Perceiver(const io::CellDescription& cell, const PerceptionOptions& options);
  ~Perceiver();
  Perceiver(const Perceiver&) = delete;
  Perceiver& operator=(const Perceiver&) = delete;

  double setup_time() const { return setup_time_; }  // s, building the model clouds
  // `world_points`: the camera's points in the world frame (non-finite rows are skipped).
  // Detections in `scene` are named stand1.., fuse1.. (parts by their kind's prefix) in order of
  // world y, then x. Throws Error when the points show no tray.
  PerceptionSummary Run(const io::Points3& world_points, io::Scene* scene,
                        std::vector<Detection>* detections = nullptr) const;

 private:
  io::CellDescription cell_;
  PerceptionOptions options_;
  std::unique_ptr<PoseRefiner> refiner_;
  double setup_time_ = 0.0;
};

PerceptionSummary RunPerception(const PerceptionOptions& options, const io::CellDescription& cell,
                                const io::Points3& world_points, io::Scene* scene,
                                std::vector<Detection>* detections = nullptr);

// The frame's valid depth pixels as world points through its camera model; with several depth
// frames (io::Frame::more_depths) of the fused depth (FuseDepthFrames).
io::Points3 FramePoints(const io::Frame& frame);

// Several depth frames of one view as one: per pixel, the mean of the frames' depths within
// `window` (m) of their median, where at least half the frames have data (0 elsewhere). The
// median keeps a pixel on one surface where the lateral noise lets it flip between two at an
// edge; the mean over the rest cuts the noise by up to sqrt(N).
cv::Mat FuseDepthFrames(const std::vector<cv::Mat>& depths, double window = 0.005);

}  // namespace bodyspace::perception
