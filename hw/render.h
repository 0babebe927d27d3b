#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "hw/kinect_model.h"
#include "hw/mesh_scene.h"
#include "hw/render_embree.h"
#include "io/frame_format.h"

namespace bodyspace::hw {

enum class DepthNoise {
  kNone,    // exact depth of the pixel centre's ray (to the PNG's 0.2 mm unit)
  kKinect,  // the Kinect v1 model of KinectOptions
};
const char* ToString(DepthNoise noise);
// Throws Error on an unknown name, listing the known ones.
DepthNoise DepthNoiseFromString(const std::string& name);

struct RenderOptions {
  DepthNoise noise = DepthNoise::kKinect;
  std::uint64_t seed = 1;  // the Kinect model's noise; same seed, same frame
  KinectOptions kinect;
  // Colour image: Lambertian shading under one distant light plus ambient.
  Eigen::Vector3d light_direction = Eigen::Vector3d(0.3, -0.2, 1.0);  // towards the light
  double ambient = 0.35;                                              // share of unlit colour

  bool IsValid(std::string* error) const;
};

enum class RenderStatus { kSuccess, kInvalidOptions };
const char* ToString(RenderStatus status);

struct RenderSummary {
  RenderStatus status = RenderStatus::kInvalidOptions;
  std::string message;
  std::int64_t triangles = 0;
  int pixels = 0;
  int valid_pixels = 0;       // with depth
  int missed = 0;             // the ray hit nothing
  int out_of_range = 0;       // nearer than min_depth or beyond max_depth (or the PNG's range)
  int grazing = 0;            // dropped for incidence beyond max_incidence
  int shadowed = 0;           // the projector's pattern does not reach the surface
  double build_time = 0.0;    // s, Embree BVH (0 when the scene was built beforehand)
  double primary_time = 0.0;  // s, casting the primary rays (depth and colour)
  double shadow_time = 0.0;   // s, casting the projector rays
  double total_time = 0.0;    // s, everything including noise, shading and the cloud

  bool IsSuccess() const { return status == RenderStatus::kSuccess; }
  std::string BriefReport() const;
  std::string FullReport() const;
};

// Renders one RGB-D frame of a built scene: depth (Kinect model or exact), a shaded colour image
// with per-kind colours, and the organised world-frame cloud of the depth. `parts` are the parts
// `scene` was built from (for their colours).
RenderSummary RenderFrame(const RenderOptions& options, const io::CameraDescription& camera,
                          const EmbreeScene& scene, const std::vector<ScenePart>& parts,
                          io::Frame* frame);

// Builds the scene's meshes and its Embree scene, then renders it.
RenderSummary RenderScene(const RenderOptions& options, const SceneMeshOptions& mesh_options,
                          const io::CellDescription& cell, const io::Scene& scene,
                          const std::vector<ArmCapsules>& arms, io::Frame* frame);

// The colour (BGR) a part is drawn in.
Eigen::Vector3d PartColor(const ScenePart& part);

}  // namespace bodyspace::hw
