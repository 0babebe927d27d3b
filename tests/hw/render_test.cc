#include "hw/render.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>

#include "hw/camera_model.h"
#include "io/error.h"

namespace bodyspace::hw {
namespace {

// A cell whose camera looks straight down at the tray from `height`, image x along world y
// like the reference camera.
io::CellDescription DownLookingCell(double height) {
  io::CellDescription cell;
  cell.catalogue = io::DefaultCatalogue();
  cell.camera.world_from_camera.linear() << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  cell.camera.world_from_camera.translation() = Eigen::Vector3d(0.15, 0.10, height);
  return cell;
}

struct PlaneStats {
  int n = 0;
  double mean_error = 0.0;
  double sigma = 0.0;
};

// Depth statistics over the central part of the image, which sees only the tray's top.
PlaneStats CentralStats(const io::Frame& frame, double expected) {
  PlaneStats s;
  double sum = 0.0, sum2 = 0.0;
  for (int v = 140; v < 340; ++v) {
    for (int u = 220; u < 420; ++u) {
      const float z = frame.depth.at<float>(v, u);
      if (z <= 0.0f) continue;
      ++s.n;
      sum += z - expected;
      sum2 += (z - expected) * (z - expected);
    }
  }
  s.mean_error = sum / s.n;
  s.sigma = std::sqrt(sum2 / s.n - s.mean_error * s.mean_error);
  return s;
}

io::Frame Render(const io::CellDescription& cell, const io::Scene& scene, DepthNoise noise,
                 std::uint64_t seed = 1, RenderSummary* summary_out = nullptr) {
  RenderOptions o;
  o.noise = noise;
  o.seed = seed;
  io::Frame frame;
  const RenderSummary summary = RenderScene(o, SceneMeshOptions{}, cell, scene, {}, &frame);
  EXPECT_TRUE(summary.IsSuccess()) << summary.BriefReport();
  if (summary_out != nullptr) *summary_out = summary;
  return frame;
}

TEST(KinectModel, MatchesTheReferenceNumbers) {
  const KinectModel m(KinectOptions{}, 525.0);
  // cell.md: sigma_z = 0.0012 + 0.0019 (z - 0.4)^2; step z^2 / (8 f b). (cell.md rounds the
  // step at 0.95 m to "about 2.3 mm"; with f = 525 px and b = 0.075 m the formula gives 2.9 mm.)
  EXPECT_NEAR(m.AxialSigma(0.95, 0.0), 0.0012 + 0.0019 * 0.55 * 0.55, 1e-12);
  EXPECT_NEAR(m.QuantisationStep(0.95), 0.95 * 0.95 / (8 * 525 * 0.075), 1e-12);
  EXPECT_NEAR(m.QuantisationStep(0.95), 0.00287, 0.00001);
  EXPECT_DOUBLE_EQ(m.AxialSigma(0.95, 0.5), m.AxialSigma(0.95, 0.0));  // flat below 60 deg
  EXPECT_GT(m.AxialSigma(0.95, 75 * M_PI / 180), 1.5 * m.AxialSigma(0.95, 0.0));
  // Quantised depths are f b / (k / 8) and within half a step of the input.
  for (double z : {0.6, 0.8123, 0.95, 1.3}) {
    const double q = m.QuantiseDepth(z);
    const double k = 525.0 * 0.075 / q * 8.0;
    EXPECT_NEAR(k, std::round(k), 1e-6) << z;
    EXPECT_LE(std::abs(q - z), 0.5 * m.QuantisationStep(z) * 1.01) << z;
  }
}

TEST(KinectModel, OptionsNameTheBadField) {
  KinectOptions o;
  o.baseline = -0.1;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_THAT(error, ::testing::HasSubstr("baseline"));
}

TEST(Render, PlaneWithoutNoiseHasExactDepth) {
  const io::Frame frame = Render(DownLookingCell(0.9), io::Scene{}, DepthNoise::kNone);
  const PlaneStats s = CentralStats(frame, 0.9);
  EXPECT_EQ(s.n, 200 * 200);
  EXPECT_LT(std::abs(s.mean_error), 1e-3);
  EXPECT_LT(std::abs(s.mean_error), 1e-4);  // the PNG's unit is 0.2 mm
  EXPECT_LT(s.sigma, 1e-4);
}

TEST(Render, PlaneWithKinectNoiseHasTheModelsSigma) {
  const io::Frame frame = Render(DownLookingCell(0.9), io::Scene{}, DepthNoise::kKinect, 11);
  const PlaneStats s = CentralStats(frame, 0.9);
  const double expected = KinectModel(KinectOptions{}, 525.0).ExpectedPlaneSigma(0.9);
  EXPECT_GT(s.n, 200 * 200 * 0.99);  // nothing to shadow on a bare plane
  EXPECT_LT(std::abs(s.mean_error), 1e-3);
  EXPECT_NEAR(s.sigma, expected, 0.1 * expected) << "expected " << expected;
}

TEST(Render, SameSeedSameFrameOtherSeedOtherNoise) {
  const io::CellDescription cell = DownLookingCell(0.9);
  const io::Frame a = Render(cell, io::Scene{}, DepthNoise::kKinect, 5);
  const io::Frame b = Render(cell, io::Scene{}, DepthNoise::kKinect, 5);
  const io::Frame c = Render(cell, io::Scene{}, DepthNoise::kKinect, 6);
  EXPECT_EQ(cv::countNonZero(a.depth != b.depth), 0);
  EXPECT_GT(cv::countNonZero(a.depth != c.depth), 1000);
}

io::Scene StandScene(bool filled) {
  io::Scene scene;
  io::SceneObject stand;
  stand.id = "stand1";
  stand.kind = "stand-3x14";
  stand.position = Eigen::Vector3d(0.15, 0.10, 0.0);  // under the camera
  if (filled) stand.filled = {"stand1/h1"};
  scene.objects.push_back(stand);
  return scene;
}

double DepthAt(const io::Frame& frame, const Eigen::Vector3d& world) {
  const CameraModel camera(frame.camera);
  Eigen::Vector2d uv;
  EXPECT_TRUE(camera.Project(world, &uv, nullptr));
  return frame.depth.at<float>(static_cast<int>(std::lround(uv.y())),
                               static_cast<int>(std::lround(uv.x())));
}

TEST(Render, HolesShowAsWellsAndFilledHolesShowTheirPart) {
  const io::CellDescription cell = DownLookingCell(0.9);
  const io::Frame frame = Render(cell, StandScene(true), DepthNoise::kNone);
  // Camera at 0.9 m: stand top 0.040 m, an empty hole's floor 0.015 m, a fuse in h1 0.066 m.
  const double h1 = 0.15 - 0.045, h3 = 0.15 + 0.045;
  EXPECT_NEAR(DepthAt(frame, {h1, 0.10, 0.066}), 0.9 - 0.066, 2e-4);
  EXPECT_NEAR(DepthAt(frame, {0.15, 0.10, 0.015}), 0.9 - 0.015, 2e-4);  // h2, empty
  EXPECT_NEAR(DepthAt(frame, {h3, 0.10, 0.015}), 0.9 - 0.015, 2e-4);
  EXPECT_NEAR(DepthAt(frame, {0.15 + 0.020, 0.10 + 0.015, 0.040}), 0.9 - 0.040, 2e-4);
  // The cloud is the depth in the world frame.
  const CameraModel camera(frame.camera);
  Eigen::Vector2d uv;
  camera.Project({h1, 0.10, 0.066}, &uv, nullptr);
  const Eigen::Index row = std::lround(uv.y()) * frame.camera.width + std::lround(uv.x());
  EXPECT_NEAR(frame.cloud(row, 2), 0.066, 2e-4);
  EXPECT_NEAR(frame.cloud(row, 0), h1, 2e-3);
}

TEST(Render, ProjectorShadowsOnlyWithTheKinectModel) {
  const io::CellDescription cell = DownLookingCell(0.9);
  RenderSummary with, without;
  Render(cell, StandScene(true), DepthNoise::kKinect, 3, &with);
  Render(cell, StandScene(true), DepthNoise::kNone, 3, &without);
  // The 40 mm stand casts a band of about b h / (z - h) = 3.5 mm beside its +x image side.
  EXPECT_GT(with.shadowed, 100);
  EXPECT_EQ(without.shadowed, 0);
  EXPECT_EQ(without.valid_pixels + without.missed, without.pixels);
}

TEST(Render, InvalidOptionsAreReportedNotThrown) {
  RenderOptions o;
  o.kinect.max_incidence = 0.0;
  io::Frame frame;
  const RenderSummary s =
      RenderScene(o, SceneMeshOptions{}, DownLookingCell(0.9), io::Scene{}, {}, &frame);
  EXPECT_EQ(s.status, RenderStatus::kInvalidOptions);
  EXPECT_THAT(s.message, ::testing::HasSubstr("max_incidence"));
}

TEST(Render, UnknownNoiseNameListsTheKnownOnes) {
  try {
    DepthNoiseFromString("gaussian");
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("kinect, none"));
  }
}

TEST(Render, PacketAndSingleRaysAgree) {
  const io::CellDescription cell = DownLookingCell(0.9);
  const std::vector<ScenePart> parts = BuildSceneParts(cell, StandScene(true), {});
  const EmbreeScene scene(parts);
  const CameraModel camera(cell.camera);
  PixelHits a, b;
  scene.CastPrimary(camera, nullptr, nullptr, &a);
  scene.CastPrimarySingle(camera, &b);
  int differ = 0;
  for (std::size_t i = 0; i < a.depth.size(); ++i) {
    differ += a.part[i] != b.part[i] || std::abs(a.depth[i] - b.depth[i]) > 1e-5f;
  }
  EXPECT_EQ(differ, 0);
}

}  // namespace
}  // namespace bodyspace::hw
