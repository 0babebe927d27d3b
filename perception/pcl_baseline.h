#pragma once

// perception's side of the ISA firewall (io/isa_world.h): PCL's RANSAC, Euclidean clustering
// and ICP, compiled at baseline x86-64 into bodyspace_perception_baseline. Plain buffers and PODs
// only (points as float triples, transforms as 16 floats column-major), never Eigen types: their
// alignment differs between the worlds. The callers (tray_extraction.cc, object_clusters.cc,
// pose_refinement.cc) keep the Eigen-typed interfaces of perception/.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "io/isa_world.h"

namespace bodyspace::perception::baseline {

struct Xyz {
  float x, y, z;
};

struct RansacPlaneSettings {
  double max_tilt;   // rad from horizontal
  double threshold;  // m
  int iterations;
};
// PCL's RANSAC of a plane within max_tilt of horizontal, coefficients refined over its inliers;
// returns the inlier count (0: no plane, `coefficients` untouched).
BODYSPACE_BASELINE_API int RansacPlane(const std::vector<Xyz>& points,
                                       const RansacPlaneSettings& settings, double coefficients[4]);
// PCL's centroid and covariance of points[indices], and the normal of least variance.
BODYSPACE_BASELINE_API void PlaneLeastSquares(const std::vector<Xyz>& points,
                                              const std::vector<int>& indices, double normal[3],
                                              double centroid[3]);

// PCL's EuclideanClusterExtraction over a k-d tree: index lists, largest first.
BODYSPACE_BASELINE_API std::vector<std::vector<int>> EuclideanClusters(
    const std::vector<Xyz>& points, double tolerance, int min_points, int max_points);

// A fixed model cloud with its exact nearest-point search (buckets `bucket` m wide, reaching
// `max_radius` m beyond the model), shared by ICP and the caller.
class IcpModel;
struct IcpModelDeleter {
  BODYSPACE_BASELINE_API void operator()(IcpModel* model) const;
};
using IcpModelPtr = std::unique_ptr<IcpModel, IcpModelDeleter>;
BODYSPACE_BASELINE_API IcpModelPtr MakeIcpModel(const std::vector<Xyz>& points, float bucket,
                                                float max_radius);
// The index of the model point nearest `q` and its squared distance; -1 when none lies within
// the model's reach.
BODYSPACE_BASELINE_API int NearestModelPoint(const IcpModel& model, const Xyz& q, float* d2);

struct IcpSettings {
  int max_iterations;
  double transformation_epsilon;
  double rotation_epsilon;      // a cosine
  double max_correspondence;    // m, first pass
  double final_correspondence;  // m, second pass from the first's result
};
struct IcpOutcome {
  float transform[16];  // column-major, maps the source onto the model
  int iterations;       // of both passes
  std::int32_t converged;
};
// PCL's point-to-point ICP with 2-D transformation estimation (x, y, yaw), in two passes.
BODYSPACE_BASELINE_API IcpOutcome AlignIcp(const IcpModel& model, const std::vector<Xyz>& source,
                                           const IcpSettings& settings);
// pcl::transformPointCloud of `points` by `transform` (column-major).
BODYSPACE_BASELINE_API std::vector<Xyz> TransformPoints(const std::vector<Xyz>& points,
                                                        const float transform[16]);

// The world this library was compiled in.
BODYSPACE_BASELINE_API io::IsaWorld World();
inline constexpr std::size_t kInterfaceBytes = sizeof(Xyz) + sizeof(RansacPlaneSettings) +
                                               sizeof(IcpSettings) + sizeof(IcpOutcome) +
                                               sizeof(IcpModelPtr);

}  // namespace bodyspace::perception::baseline

namespace bodyspace::perception {
// Native side (pcl_firewall.cc): throws io::Error once per process, before the first PCL call,
// when this library's world cannot share the heap with PCL or the interface (io/isa_world.h).
void CheckPclFirewall();
}  // namespace bodyspace::perception
