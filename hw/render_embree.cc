#include "hw/render_embree.h"

#include <embree3/rtcore.h>

#include <chrono>
#include <cstring>
#include <limits>
#include <string>

#include "io/error.h"

namespace bodyspace::hw {

struct EmbreeScene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::string first_error;
};

namespace {

void OnEmbreeError(void* user, RTCError code, const char* message) {
  auto* first_error = static_cast<std::string*>(user);
  if (first_error->empty()) {
    *first_error = "Embree error " + std::to_string(static_cast<int>(code)) + ": " +
                   (message != nullptr ? message : "");
  }
}

constexpr int kTile = 4;  // 4 x 4 pixels = one 16-wide packet

}  // namespace

EmbreeScene::EmbreeScene(const std::vector<ScenePart>& parts) : impl_(std::make_unique<Impl>()) {
  const auto start = std::chrono::steady_clock::now();
  // One thread: the cell's scenes are small (tens of thousands of triangles), and callers that
  // want parallelism render several frames at once instead.
  impl_->device = rtcNewDevice("threads=1");
  if (impl_->device == nullptr) throw Error("Embree: cannot create a device");
  rtcSetDeviceErrorFunction(impl_->device, OnEmbreeError, &impl_->first_error);
  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const TriangleMesh& mesh = parts[i].mesh;
    if (mesh.triangles.empty()) continue;
    std::string error;
    if (!mesh.IsValid(&error)) throw Error("scene part \"" + parts[i].name + "\": " + error);
    RTCGeometry geometry = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vertices = static_cast<float*>(
        rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                3 * sizeof(float), mesh.vertices.size()));
    auto* indices = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                3 * sizeof(unsigned), mesh.triangles.size()));
    if (vertices == nullptr || indices == nullptr) {
      rtcReleaseGeometry(geometry);
      throw Error("Embree: cannot allocate geometry buffers: " + impl_->first_error);
    }
    for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
      std::memcpy(vertices + 3 * v, mesh.vertices[v].data(), 3 * sizeof(float));
    }
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
      for (int k = 0; k < 3; ++k) indices[3 * t + k] = static_cast<unsigned>(mesh.triangles[t][k]);
    }
    rtcCommitGeometry(geometry);
    rtcAttachGeometryByID(impl_->scene, geometry, static_cast<unsigned>(i));
    rtcReleaseGeometry(geometry);
    triangles_ += static_cast<std::int64_t>(mesh.triangles.size());
  }
  rtcCommitScene(impl_->scene);
  if (!impl_->first_error.empty()) throw Error(impl_->first_error);
  build_time_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

EmbreeScene::~EmbreeScene() {
  if (impl_->scene != nullptr) rtcReleaseScene(impl_->scene);
  if (impl_->device != nullptr) rtcReleaseDevice(impl_->device);
}

namespace {

void ResizeHits(const CameraModel& camera, PixelHits* hits) {
  hits->width = camera.width();
  hits->height = camera.height();
  const std::size_t n = static_cast<std::size_t>(hits->width) * hits->height;
  hits->depth.assign(n, std::numeric_limits<float>::infinity());
  hits->part.assign(n, -1);
  hits->normal.assign(n, Eigen::Vector3f::Zero());
}

void StoreHit(std::size_t pixel, float t, unsigned geometry, float nx, float ny, float nz,
              PixelHits* hits) {
  if (geometry == RTC_INVALID_GEOMETRY_ID) return;
  hits->depth[pixel] = t;
  hits->part[pixel] = static_cast<int>(geometry);
  Eigen::Vector3f n(nx, ny, nz);
  const float norm = n.norm();
  hits->normal[pixel] = norm > 0.0f ? Eigen::Vector3f(n / norm) : Eigen::Vector3f::UnitZ();
}

}  // namespace

void EmbreeScene::CastPrimary(const CameraModel& camera, const float* jitter_u,
                              const float* jitter_v, PixelHits* hits) const {
  ResizeHits(camera, hits);
  const int w = camera.width(), h = camera.height();
  const Eigen::Matrix3f r = camera.world_from_camera().linear().cast<float>();
  const Eigen::Vector3f c = camera.CentreInWorld().cast<float>();
  const auto& d = camera.description();
  const float fx = static_cast<float>(d.fx), fy = static_cast<float>(d.fy);
  const float cx = static_cast<float>(d.cx), cy = static_cast<float>(d.cy);
  // Primary rays of a 4 x 4 tile leave one point in nearly the same direction, so they visit the
  // same BVH nodes: the COHERENT flag lets Embree traverse them as one packet (one node test for
  // all 16), which is where the 5-7x speed-up over single rays comes from (facts.md: 2.4-3.4 ms
  // vs 16-23 ms a frame).
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  RTCRayHit16 rh;
  alignas(64) int valid[16];
  for (int ty = 0; ty < h; ty += kTile) {
    for (int tx = 0; tx < w; tx += kTile) {
      for (int k = 0; k < 16; ++k) {
        const int u = tx + (k & 3), v = ty + (k >> 2);
        valid[k] = (u < w && v < h) ? -1 : 0;
        float su = static_cast<float>(u), sv = static_cast<float>(v);
        if (valid[k] != 0 && jitter_u != nullptr) {
          const std::size_t p = static_cast<std::size_t>(v) * w + u;
          su += jitter_u[p];
          sv += jitter_v[p];
        }
        // Scaled so the camera-frame z of the direction is 1: the hit's t is its depth.
        const Eigen::Vector3f dir = r * Eigen::Vector3f((su - cx) / fx, (sv - cy) / fy, 1.0f);
        rh.ray.org_x[k] = c.x();
        rh.ray.org_y[k] = c.y();
        rh.ray.org_z[k] = c.z();
        rh.ray.dir_x[k] = dir.x();
        rh.ray.dir_y[k] = dir.y();
        rh.ray.dir_z[k] = dir.z();
        rh.ray.tnear[k] = 0.0f;
        rh.ray.tfar[k] = std::numeric_limits<float>::infinity();
        rh.ray.time[k] = 0.0f;
        rh.ray.mask[k] = 0xFFFFFFFFu;
        rh.ray.id[k] = static_cast<unsigned>(k);
        rh.ray.flags[k] = 0;
        rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
      }
      rtcIntersect16(valid, impl_->scene, &context, &rh);
      for (int k = 0; k < 16; ++k) {
        if (valid[k] == 0) continue;
        const int u = tx + (k & 3), v = ty + (k >> 2);
        StoreHit(static_cast<std::size_t>(v) * w + u, rh.ray.tfar[k], rh.hit.geomID[k],
                 rh.hit.Ng_x[k], rh.hit.Ng_y[k], rh.hit.Ng_z[k], hits);
      }
    }
  }
}

void EmbreeScene::CastPrimarySingle(const CameraModel& camera, PixelHits* hits) const {
  ResizeHits(camera, hits);
  const int w = camera.width(), h = camera.height();
  const Eigen::Vector3f c = camera.CentreInWorld().cast<float>();
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const Eigen::Vector3f dir = camera.RayInWorld(u, v).cast<float>();
      rh.ray.org_x = c.x();
      rh.ray.org_y = c.y();
      rh.ray.org_z = c.z();
      rh.ray.dir_x = dir.x();
      rh.ray.dir_y = dir.y();
      rh.ray.dir_z = dir.z();
      rh.ray.tnear = 0.0f;
      rh.ray.tfar = std::numeric_limits<float>::infinity();
      rh.ray.time = 0.0f;
      rh.ray.mask = 0xFFFFFFFFu;
      rh.ray.id = 0;
      rh.ray.flags = 0;
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(impl_->scene, &context, &rh);
      StoreHit(static_cast<std::size_t>(v) * w + u, rh.ray.tfar, rh.hit.geomID, rh.hit.Ng_x,
               rh.hit.Ng_y, rh.hit.Ng_z, hits);
    }
  }
}

void EmbreeScene::Occluded(const std::vector<Eigen::Vector3f>& origins,
                           const Eigen::Vector3f& target,
                           std::vector<std::uint8_t>* blocked) const {
  blocked->assign(origins.size(), 0);
  // Shadow rays of neighbouring pixels converge on one point (the projector), so they are as
  // coherent as the primary rays.
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  RTCRay16 ray;
  alignas(64) int valid[16];
  for (std::size_t base = 0; base < origins.size(); base += 16) {
    for (int k = 0; k < 16; ++k) {
      const std::size_t i = base + k;
      valid[k] = i < origins.size() ? -1 : 0;
      const Eigen::Vector3f o = valid[k] != 0 ? origins[i] : target - Eigen::Vector3f::UnitZ();
      const Eigen::Vector3f dir = target - o;  // t in [0, 1) spans the segment
      ray.org_x[k] = o.x();
      ray.org_y[k] = o.y();
      ray.org_z[k] = o.z();
      ray.dir_x[k] = dir.x();
      ray.dir_y[k] = dir.y();
      ray.dir_z[k] = dir.z();
      ray.tnear[k] = 0.0f;
      ray.tfar[k] = 1.0f - 1e-6f;
      ray.time[k] = 0.0f;
      ray.mask[k] = 0xFFFFFFFFu;
      ray.id[k] = static_cast<unsigned>(k);
      ray.flags[k] = 0;
    }
    rtcOccluded16(valid, impl_->scene, &context, &ray);
    for (int k = 0; k < 16; ++k) {
      // Embree marks an occluded ray by setting its tfar to -inf.
      if (valid[k] != 0 && ray.tfar[k] < 0.0f) (*blocked)[base + k] = 1;
    }
  }
}

}  // namespace bodyspace::hw
