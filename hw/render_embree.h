#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "hw/camera_model.h"
#include "hw/mesh_scene.h"

namespace bodyspace::hw {

// Per-pixel result of casting the camera's rays.
struct PixelHits {
  int width = 0;
  int height = 0;
  std::vector<float> depth;             // camera z of the hit (m); +inf where nothing was hit
  std::vector<int> part;                // index into the parts the scene was built from; -1: miss
  std::vector<Eigen::Vector3f> normal;  // unit geometric normal (world), sign as the mesh winds
};

// One Embree 3 scene (static triangle geometry, one geometry per ScenePart, geometry id = part
// index) on its own single-threaded device. Immutable once built; casting is thread-safe.
class EmbreeScene {
 public:
  // Throws Error when Embree reports a problem.
  explicit EmbreeScene(const std::vector<ScenePart>& parts);
  ~EmbreeScene();
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  std::int64_t triangles() const { return triangles_; }
  double build_time() const { return build_time_; }  // s, BVH build

  // Casts a primary ray through every pixel (u + jitter_u, v + jitter_v) (jitter may be null:
  // pixel centres) in 4 x 4 tiles of 16-wide packets. Depth is stored per pixel (u, v).
  void CastPrimary(const CameraModel& camera, const float* jitter_u, const float* jitter_v,
                   PixelHits* hits) const;
  // The same one ray at a time (rtcIntersect1), for comparison in the benchmark.
  void CastPrimarySingle(const CameraModel& camera, PixelHits* hits) const;
  // For each origin, whether the segment from it to `target` is blocked (packets of 16).
  void Occluded(const std::vector<Eigen::Vector3f>& origins, const Eigen::Vector3f& target,
                std::vector<std::uint8_t>* blocked) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::int64_t triangles_ = 0;
  double build_time_ = 0.0;
};

}  // namespace bodyspace::hw
