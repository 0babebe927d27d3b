#include "hw/render.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <sstream>

#include "io/error.h"

namespace bodyspace::hw {

const char* ToString(DepthNoise noise) {
  switch (noise) {
    case DepthNoise::kNone:
      return "none";
    case DepthNoise::kKinect:
      return "kinect";
  }
  return "unknown";
}

DepthNoise DepthNoiseFromString(const std::string& name) {
  if (name == "none") return DepthNoise::kNone;
  if (name == "kinect") return DepthNoise::kKinect;
  throw Error("unknown depth noise \"" + name + "\" (known: kinect, none)");
}

const char* ToString(RenderStatus status) {
  switch (status) {
    case RenderStatus::kSuccess:
      return "success";
    case RenderStatus::kInvalidOptions:
      return "invalid-options";
  }
  return "unknown";
}

bool RenderOptions::IsValid(std::string* error) const {
  if (!kinect.IsValid(error)) {
    if (error != nullptr) *error = "kinect." + *error;
    return false;
  }
  if (!light_direction.allFinite() || light_direction.norm() < 1e-9) {
    if (error != nullptr) *error = "light_direction: must be a finite non-zero vector";
    return false;
  }
  if (!(ambient >= 0.0 && ambient <= 1.0)) {
    if (error != nullptr) *error = "ambient = " + std::to_string(ambient) + ": must be in [0, 1]";
    return false;
  }
  return true;
}

std::string RenderSummary::BriefReport() const {
  std::ostringstream s;
  if (!IsSuccess()) {
    s << "render: " << ToString(status) << ": " << message;
    return s.str();
  }
  s.precision(3);
  s << "render: " << pixels << " px, " << std::fixed << 100.0 * valid_pixels / std::max(1, pixels)
    << " % with depth, " << triangles << " triangles, rays " << 1e3 * primary_time
    << " ms + shadow " << 1e3 * shadow_time << " ms, total " << 1e3 * total_time << " ms";
  return s.str();
}

std::string RenderSummary::FullReport() const {
  std::ostringstream s;
  s << "Render summary\n"
    << "  status          " << ToString(status) << (message.empty() ? "" : ": " + message) << "\n"
    << "  triangles       " << triangles << "\n"
    << "  pixels          " << pixels << "\n"
    << "  with depth      " << valid_pixels << "\n"
    << "  missed          " << missed << "\n"
    << "  out of range    " << out_of_range << "\n"
    << "  grazing         " << grazing << "\n"
    << "  shadowed        " << shadowed << "\n"
    << "  BVH build       " << 1e3 * build_time << " ms\n"
    << "  primary rays    " << 1e3 * primary_time << " ms\n"
    << "  projector rays  " << 1e3 * shadow_time << " ms\n"
    << "  total           " << 1e3 * total_time << " ms\n";
  return s.str();
}

Eigen::Vector3d PartColor(const ScenePart& part) {
  // BGR, 0..255.
  switch (part.surface) {
    case SurfaceKind::kFloor:
      return {70, 70, 75};
    case SurfaceKind::kTray:
      return {185, 190, 190};
    case SurfaceKind::kArm:
      return {40, 170, 230};  // Staubli yellow-orange
    case SurfaceKind::kObject:
    case SurfaceKind::kInsertedPart:
      break;
  }
  if (part.kind == "fuse-14x51") return {40, 40, 210};
  if (part.kind == "fuse-10x38") return {30, 140, 240};
  if (part.kind == "stand-3x14") return {190, 90, 40};
  if (part.kind == "stand-4x10") return {70, 160, 50};
  // Other catalogues: a stable colour per kind name.
  const std::size_t h = std::hash<std::string>{}(part.kind);
  return {60.0 + static_cast<double>(h % 180), 60.0 + static_cast<double>((h / 180) % 180),
          60.0 + static_cast<double>((h / 32400) % 180)};
}

RenderSummary RenderFrame(const RenderOptions& options, const io::CameraDescription& camera_desc,
                          const EmbreeScene& scene, const std::vector<ScenePart>& parts,
                          io::Frame* frame) {
  const auto start = std::chrono::steady_clock::now();
  auto seconds_since = [](std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  };
  RenderSummary summary;
  if (!options.IsValid(&summary.message)) return summary;
  const CameraModel camera(camera_desc);
  const int w = camera.width(), h = camera.height();
  const std::size_t n = static_cast<std::size_t>(w) * h;
  const bool kinect = options.noise == DepthNoise::kKinect;
  const KinectOptions& ko = options.kinect;
  const KinectModel model(ko, camera_desc.fx);
  summary.pixels = static_cast<int>(n);
  summary.triangles = scene.triangles();

  // Lateral noise: every pixel's depth is sampled at a jittered position.
  const bool jitter = kinect && ko.lateral_sigma_px > 0.0;
  std::vector<float> ju, jv;
  if (jitter) {
    ju.resize(n);
    jv.resize(n);
    for (std::size_t p = 0; p < n; ++p) {
      ju[p] = static_cast<float>(ko.lateral_sigma_px * PixelNormal(options.seed, p, 0));
      jv[p] = static_cast<float>(ko.lateral_sigma_px * PixelNormal(options.seed, p, 1));
    }
  }
  auto t0 = std::chrono::steady_clock::now();
  PixelHits hits;
  scene.CastPrimary(camera, jitter ? ju.data() : nullptr, jitter ? jv.data() : nullptr, &hits);
  // The colour camera has no such noise: it sees the pixel centres.
  PixelHits centre_hits;
  if (jitter) scene.CastPrimary(camera, nullptr, nullptr, &centre_hits);
  const PixelHits& colour_hits = jitter ? centre_hits : hits;
  summary.primary_time = seconds_since(t0);

  const Eigen::Matrix3d r = camera.world_from_camera().linear();
  const Eigen::Vector3d centre = camera.CentreInWorld();
  // The projector sits one baseline along the image's +x axis from the IR camera.
  const Eigen::Vector3d projector = centre + ko.baseline * r.col(0);
  std::vector<float> incidence(n, 0.0f);
  std::vector<std::uint8_t> keep(n, 0);
  std::vector<Eigen::Vector3f> shadow_origins;
  std::vector<std::size_t> shadow_pixels;
  for (std::size_t p = 0; p < n; ++p) {
    if (hits.part[p] < 0) {
      ++summary.missed;
      continue;
    }
    const int u = static_cast<int>(p % w), v = static_cast<int>(p / w);
    const double su = u + (jitter ? ju[p] : 0.0f), sv = v + (jitter ? jv[p] : 0.0f);
    const Eigen::Vector3d dir = camera.RayInWorld(su, sv);
    const double t = hits.depth[p];
    Eigen::Vector3d normal = hits.normal[p].cast<double>();
    const double cos_incidence = std::abs(normal.dot(dir)) / dir.norm();
    incidence[p] = static_cast<float>(std::acos(std::clamp(cos_incidence, 0.0, 1.0)));
    if (!kinect) {
      if (t > io::kMaxPngDepth) {
        ++summary.out_of_range;
        continue;
      }
      keep[p] = 1;
      continue;
    }
    if (t < ko.min_depth || t > std::min(ko.max_depth, io::kMaxPngDepth)) {
      ++summary.out_of_range;
      continue;
    }
    if (incidence[p] > ko.max_incidence) {
      ++summary.grazing;
      continue;
    }
    if (ko.projector_shadow) {
      if (normal.dot(dir) > 0.0) normal = -normal;  // the side the camera sees
      const Eigen::Vector3d point = centre + t * dir;
      if (normal.dot(projector - point) <= 0.0) {
        // The projector lies behind the surface the camera sees: no pattern there.
        ++summary.shadowed;
        continue;
      }
      // Start the projector ray a hair off the surface so that it does not hit itself.
      shadow_origins.push_back((point + 2e-5 * normal).cast<float>());
      shadow_pixels.push_back(p);
    }
    keep[p] = 1;
  }
  if (!shadow_origins.empty()) {
    t0 = std::chrono::steady_clock::now();
    std::vector<std::uint8_t> blocked;
    scene.Occluded(shadow_origins, projector.cast<float>(), &blocked);
    for (std::size_t i = 0; i < blocked.size(); ++i) {
      if (blocked[i] != 0) {
        keep[shadow_pixels[i]] = 0;
        ++summary.shadowed;
      }
    }
    summary.shadow_time = seconds_since(t0);
  }

  frame->camera = camera_desc;
  frame->depth = cv::Mat(h, w, CV_32FC1, cv::Scalar(0.0f));
  for (std::size_t p = 0; p < n; ++p) {
    if (keep[p] == 0) continue;
    double z = hits.depth[p];
    if (kinect) {
      z += model.AxialSigma(z, incidence[p]) * PixelNormal(options.seed, p, 2);
      z = model.QuantiseDepth(z);
    }
    z = io::RoundToDepthUnit(z);
    if (!(z > 0.0 && z <= io::kMaxPngDepth)) {
      ++summary.out_of_range;
      continue;
    }
    frame->depth.at<float>(static_cast<int>(p / w), static_cast<int>(p % w)) =
        static_cast<float>(z);
    ++summary.valid_pixels;
  }

  // Colour: per-part albedo, Lambert with the normal turned towards the camera.
  const Eigen::Vector3d light = options.light_direction.normalized();
  std::vector<Eigen::Vector3d> albedo;
  for (const ScenePart& part : parts) albedo.push_back(PartColor(part));
  frame->color = cv::Mat(h, w, CV_8UC3, cv::Scalar(0, 0, 0));
  for (std::size_t p = 0; p < n; ++p) {
    const int part = colour_hits.part[p];
    if (part < 0 || part >= static_cast<int>(albedo.size())) continue;
    const int u = static_cast<int>(p % w), v = static_cast<int>(p / w);
    Eigen::Vector3d normal = colour_hits.normal[p].cast<double>();
    if (normal.dot(camera.RayInWorld(u, v)) > 0.0) normal = -normal;
    const double shade =
        options.ambient + (1.0 - options.ambient) * std::max(0.0, normal.dot(light));
    const Eigen::Vector3d c = (shade * albedo[part]).cwiseMin(255.0);
    frame->color.at<cv::Vec3b>(v, u) =
        cv::Vec3b(static_cast<unsigned char>(c[0]), static_cast<unsigned char>(c[1]),
                  static_cast<unsigned char>(c[2]));
  }
  frame->cloud = camera.DepthToWorldPoints(frame->depth);
  summary.status = RenderStatus::kSuccess;
  summary.total_time = seconds_since(start);
  return summary;
}

RenderSummary RenderScene(const RenderOptions& options, const SceneMeshOptions& mesh_options,
                          const io::CellDescription& cell, const io::Scene& scene,
                          const std::vector<ArmCapsules>& arms, io::Frame* frame) {
  RenderSummary summary;
  std::string error;
  if (!options.IsValid(&error)) {
    summary.message = error;
    return summary;
  }
  if (!mesh_options.IsValid(&error)) {
    summary.message = "meshes: " + error;
    return summary;
  }
  const auto start = std::chrono::steady_clock::now();
  const std::vector<ScenePart> parts = BuildSceneParts(cell, scene, arms, mesh_options);
  const EmbreeScene embree(parts);
  summary = RenderFrame(options, cell.camera, embree, parts, frame);
  summary.build_time = embree.build_time();
  summary.total_time =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace bodyspace::hw
