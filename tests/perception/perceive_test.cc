#include "perception/perceive.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "datasets/scene_generator.h"
#include "hw/cell.h"
#include "hw/render.h"
#include "hw/render_stage.h"
#include "io/error.h"
#include "io/manifest.h"
#include "perception/detection_metrics.h"
#include "perception/perceive_stage.h"
#include "tests/io/test_dir.h"

namespace bodyspace::perception {
namespace {
using ::testing::HasSubstr;
namespace fs = std::filesystem;

const io::CellDescription& ReferenceCell() {
  static const io::CellDescription cell = io::ReadCellDescription(io::ReferenceCellPath());
  return cell;
}

io::SceneObject Object(const std::string& id, const std::string& kind, double x, double y,
                       double yaw = 0.0, std::vector<std::string> filled = {}) {
  io::SceneObject o;
  o.id = id;
  o.kind = kind;
  o.position = Eigen::Vector3d(x, y, 0.0);
  o.yaw = yaw;
  o.filled = std::move(filled);
  return o;
}

io::Frame Render(const io::Scene& scene, std::uint64_t seed,
                 hw::DepthNoise noise = hw::DepthNoise::kKinect) {
  hw::RenderOptions o;
  o.noise = noise;
  o.seed = seed;
  io::Frame frame;
  const hw::RenderSummary s =
      hw::RenderScene(o, hw::SceneMeshOptions{}, ReferenceCell(), scene, {}, &frame);
  EXPECT_TRUE(s.IsSuccess()) << s.BriefReport();
  return frame;
}

io::Scene Perceive(const io::Frame& frame, PerceptionSummary* summary_out = nullptr) {
  io::Scene detected;
  const PerceptionSummary s =
      RunPerception(PerceptionOptions{}, ReferenceCell(), FramePoints(frame), &detected);
  EXPECT_TRUE(s.IsSuccess()) << s.BriefReport();
  if (summary_out != nullptr) *summary_out = s;
  return detected;
}

io::Scene FixedScene() {
  io::Scene s;
  s.objects = {Object("stand1", "stand-3x14", 0.25, -0.10, 0.5, {"stand1/h2"}),
               Object("stand2", "stand-4x10", 0.00, 0.10, -1.2, {"stand2/h1", "stand2/h4"}),
               Object("fuse1", "fuse-14x51", 0.10, 0.30),
               Object("fuse2", "fuse-10x38", 0.30, 0.35),
               Object("fuse3", "fuse-14x51", -0.12, -0.22),
               Object("fuse4", "fuse-10x38", 0.42, 0.05)};
  return s;
}

TEST(Perceive, FixedSceneIsDetectedCompletely) {
  const io::Scene truth = FixedScene();
  PerceptionSummary summary;
  const io::Scene detected = Perceive(Render(truth, 7), &summary);
  const SceneComparison c = CompareScenes(truth, detected, ReferenceCell().catalogue);
  EXPECT_EQ(c.matched, 6) << summary.FullReport();
  EXPECT_EQ(c.false_positives, 0);
  EXPECT_EQ(c.kind_correct, 6);
  for (const ObjectMatch& m : c.matches) {
    EXPECT_LT(m.distance, 0.003) << truth.objects[m.truth].id;
    EXPECT_LT(m.yaw_error, 2.0 * M_PI / 180) << truth.objects[m.truth].id;
  }
  EXPECT_EQ(c.holes, 7);
  EXPECT_EQ(c.hole_state_correct, 7);
  for (const io::SceneObject& o : detected.objects) {
    ASSERT_TRUE(o.confidence.has_value());
    EXPECT_GT(*o.confidence, 0.5) << o.id;
  }
  // The output is a valid scene file (ids, kinds, holes, no overlaps).
  std::stringstream text;
  io::WriteScene(text, detected);
  EXPECT_NO_THROW(io::ReadScene(text, ReferenceCell().catalogue, "detected.json"));
}

TEST(Perceive, PartStandingInAHoleIsAFilledHoleNotALoosePart) {
  io::Scene truth;
  // Under the camera (no wall of the part in view: its top is a separate patch 26 mm above the
  // stand's) and near the edge of the view.
  truth.objects = {Object("stand1", "stand-3x14", 0.15, 0.10, 0.0, {"stand1/h1", "stand1/h3"}),
                   Object("stand2", "stand-4x10", 0.40, 0.40, 0.3, {"stand2/h2"})};
  const io::Scene detected = Perceive(Render(truth, 3));
  ASSERT_EQ(detected.objects.size(), 2u);
  for (const io::SceneObject& o : detected.objects)
    EXPECT_EQ(o.kind.rfind("stand", 0), 0u) << o.kind;
  const SceneComparison c = CompareScenes(truth, detected, ReferenceCell().catalogue);
  EXPECT_EQ(c.matched, 2);
  EXPECT_EQ(c.holes, 7);
  EXPECT_EQ(c.hole_state_correct, 7);
}

TEST(Perceive, TouchingObjectsAreSeparateDetections) {
  io::Scene truth;
  const double d14 = 0.014 + 1e-5, d10 = 0.010 + 1e-5;
  truth.objects = {Object("fuse1", "fuse-14x51", 0.10, 0.20),
                   Object("fuse2", "fuse-14x51", 0.10 + d14, 0.20),
                   Object("fuse3", "fuse-10x38", 0.30, -0.10),
                   Object("fuse4", "fuse-10x38", 0.30 + 0.6 * d10, -0.10 + 0.8 * d10),
                   // A fuse leaning on a stand's long side.
                   Object("stand1", "stand-3x14", 0.0, -0.15, 0.0),
                   Object("fuse5", "fuse-14x51", 0.01, -0.15 + 0.025 + 0.007 + 1e-5)};
  PerceptionSummary summary;
  const io::Scene detected = Perceive(Render(truth, 9), &summary);
  const SceneComparison c = CompareScenes(truth, detected, ReferenceCell().catalogue);
  EXPECT_EQ(c.matched, 6) << summary.FullReport();
  EXPECT_EQ(c.kind_correct, 6);
  EXPECT_EQ(c.false_positives, 0);
  EXPECT_GE(summary.split_clusters, 3);
  for (const ObjectMatch& m : c.matches) EXPECT_LT(m.distance, 0.003) << truth.objects[m.truth].id;
  // Detections are pushed apart where noise would make them overlap: the scene stays valid.
  std::stringstream text;
  io::WriteScene(text, detected);
  EXPECT_NO_THROW(io::ReadScene(text, ReferenceCell().catalogue, "detected.json"));
}

TEST(Perceive, EmptyTrayGivesAnEmptyScene) {
  PerceptionSummary summary;
  const io::Scene detected = Perceive(Render(io::Scene{}, 4), &summary);
  EXPECT_TRUE(detected.objects.empty()) << summary.FullReport();
  EXPECT_LT(summary.plane_tilt_deg, 0.05);
}

TEST(Perceive, ExactDepthGivesSubMillimetrePoses) {
  const io::Scene truth = FixedScene();
  const io::Scene detected = Perceive(Render(truth, 1, hw::DepthNoise::kNone));
  const SceneComparison c = CompareScenes(truth, detected, ReferenceCell().catalogue);
  EXPECT_EQ(c.kind_correct, 6);
  for (const ObjectMatch& m : c.matches) EXPECT_LT(m.distance, 0.001) << truth.objects[m.truth].id;
}

// `bodyspace scene --kind scattered --seed 4`, rendered with seed 4: a fuse beside a stand whose
// top (50 points, no wall in view) ICP placed 2.4 mm off, more than the gripper centres.
TEST(Perceive, FuseCentresComeFromTheirTopDiscUnderNoise) {
  datasets::SceneOptions so;
  so.kind = datasets::LayoutKind::kScattered;
  so.seed = 4;
  io::Scene truth;
  ASSERT_TRUE(datasets::GenerateScene(hw::Cell::Load(), so, &truth).success);
  PerceptionSummary summary;
  const io::Scene detected = Perceive(Render(truth, 4), &summary);
  const SceneComparison c = CompareScenes(truth, detected, ReferenceCell().catalogue);
  EXPECT_EQ(c.kind_correct, c.truth_objects) << summary.FullReport();
  for (const ObjectMatch& m : c.matches) {
    const io::SceneObject& t = truth.objects[static_cast<std::size_t>(m.truth)];
    if (t.kind.rfind("fuse", 0) == 0) {
      EXPECT_LT(m.distance, 0.0015) << t.id;
    }
  }
}

TEST(Perceive, CylinderCentreFitIgnoresANeighboursPoints) {
  // A 14 mm top disc on a 1 mm grid 51 mm up, a near wall, and a neighbour's edge 40 mm up.
  std::vector<Eigen::Vector3d> pts;
  const Eigen::Vector2d centre(0.1003, -0.0502);
  for (double x = -0.007; x <= 0.007; x += 0.001) {
    for (double y = -0.007; y <= 0.007; y += 0.001) {
      if (x * x + y * y <= 0.007 * 0.007) pts.emplace_back(centre.x() + x, centre.y() + y, 0.051);
    }
  }
  const std::size_t top = pts.size();
  for (double a = -1.0; a <= 1.0; a += 0.1) {
    for (double z = 0.01; z < 0.045; z += 0.003) {
      pts.emplace_back(centre.x() + 0.007 * std::cos(a), centre.y() + 0.007 * std::sin(a), z);
    }
  }
  for (double y = -0.01; y <= 0.01; y += 0.001) {
    pts.emplace_back(centre.x() - 0.0085, centre.y() + y, 0.040);
  }
  io::Points3 points(static_cast<Eigen::Index>(pts.size()), 3);
  std::vector<int> indices;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    points.row(static_cast<Eigen::Index>(i)) = pts[i].transpose();
    indices.push_back(static_cast<int>(i));
  }
  const Eigen::Vector2d fitted = RefineCylinderCentre(
      PoseRefinementOptions{}, 0.007, 0.051, points, indices, centre + Eigen::Vector2d(0.002, 0.0));
  EXPECT_LT((fitted - centre).norm(), 2e-4);
  // Without its top a cylinder's centre is not fixed: the start is kept.
  const std::vector<int> wall(indices.begin() + static_cast<std::ptrdiff_t>(top), indices.end());
  EXPECT_EQ(RefineCylinderCentre(PoseRefinementOptions{}, 0.007, 0.051, points, wall, centre),
            centre);
}

// The detection nearest to (x, y), with its uncertainty.
const io::SceneObject& Nearest(const io::Scene& scene, double x, double y) {
  const io::SceneObject* best = nullptr;
  for (const io::SceneObject& o : scene.objects) {
    if (best == nullptr || (o.position.head<2>() - Eigen::Vector2d(x, y)).norm() <
                               (best->position.head<2>() - Eigen::Vector2d(x, y)).norm())
      best = &o;
  }
  EXPECT_NE(best, nullptr);
  return *best;
}

// The points of the object at (x, y) within `radius` and above the tray thinned to one in
// `keep_one_in`; with `top` > 0, its points more than 4 mm below `top` removed as well (a wall
// the projector shadows).
io::Points3 Thin(const io::Points3& points, double x, double y, double radius, int keep_one_in,
                 double top = 0.0) {
  std::vector<Eigen::Index> rows;
  int k = 0;
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    const bool on_object =
        points(i, 2) > 0.002 && std::hypot(points(i, 0) - x, points(i, 1) - y) < radius;
    if (on_object && top > 0.0 && points(i, 2) < top - 0.004) continue;
    if (on_object && k++ % keep_one_in != 0) continue;
    rows.push_back(i);
  }
  io::Points3 out(static_cast<Eigen::Index>(rows.size()), 3);
  for (std::size_t r = 0; r < rows.size(); ++r)
    out.row(static_cast<Eigen::Index>(r)) = points.row(rows[r]);
  return out;
}

double WorstSigma(const io::SceneObject& o) {
  return std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(o.uncertainty->covariance_xy)
                       .eigenvalues()
                       .maxCoeff());
}

TEST(PoseUncertainty, EveryDetectionStatesItAndTheTruthLiesWithin) {
  const io::Scene truth = FixedScene();
  const io::Scene detected = Perceive(Render(truth, 7));
  ASSERT_EQ(detected.objects.size(), truth.objects.size());
  for (const io::SceneObject& t : truth.objects) {
    const io::SceneObject& d = Nearest(detected, t.position.x(), t.position.y());
    ASSERT_TRUE(d.uncertainty.has_value()) << d.id;
    const io::PoseUncertainty& u = *d.uncertainty;
    EXPECT_GT(u.covariance_xy.determinant(), 0.0) << d.id;
    EXPECT_LT((d.position - t.position).head<2>().norm(), u.bound_xy) << d.id;
    EXPECT_LT(u.bound_xy, 0.002) << d.id;  // a clear view: well within the capture range
    const bool stand = ReferenceCell().catalogue.Get(t.kind).IsStand();
    EXPECT_EQ(u.bound_yaw > 0.0, stand) << d.id;
    EXPECT_EQ(u.yaw_variance > 0.0, stand) << d.id;
  }
}

TEST(PoseUncertainty, CovarianceGrowsWhenPointsAreRemoved) {
  const io::Scene truth = FixedScene();
  const io::Points3 all = FramePoints(Render(truth, 5));
  io::Scene full, thinned;
  ASSERT_TRUE(RunPerception(PerceptionOptions{}, ReferenceCell(), all, &full).IsSuccess());
  // One point in four of fuse1 and one in six of stand1 kept (a stand's fit uses at most
  // max_source_points of its thousands: fewer are lost to it).
  const io::Points3 fewer = Thin(Thin(all, 0.10, 0.30, 0.012, 4), 0.25, -0.10, 0.09, 6);
  ASSERT_TRUE(RunPerception(PerceptionOptions{}, ReferenceCell(), fewer, &thinned).IsSuccess());
  for (const auto& [x, y] : {std::pair{0.10, 0.30}, {0.25, -0.10}}) {
    const io::SceneObject& a = Nearest(full, x, y);
    const io::SceneObject& b = Nearest(thinned, x, y);
    ASSERT_EQ(a.kind, b.kind);
    EXPECT_GT(WorstSigma(b), 1.3 * WorstSigma(a)) << a.id;
    EXPECT_GT(b.uncertainty->bound_xy, a.uncertainty->bound_xy) << a.id;
    if (a.uncertainty->bound_yaw > 0.0) {
      EXPECT_GT(b.uncertainty->yaw_variance, 2.0 * a.uncertainty->yaw_variance) << a.id;
    }
  }
}

TEST(PoseUncertainty, AShadowedFuseIsUncertain) {
  const io::Scene truth = FixedScene();
  const io::Points3 all = FramePoints(Render(truth, 5));
  io::Scene shadowed;
  std::vector<Detection> details;
  // fuse1's wall unseen (the projector's shadow) and two thirds of its top: what is left says
  // little about its centre, and the stated bound must say so.
  ASSERT_TRUE(RunPerception(PerceptionOptions{}, ReferenceCell(),
                            Thin(all, 0.10, 0.30, 0.012, 3, /*top=*/0.051), &shadowed, &details)
                  .IsSuccess());
  const io::SceneObject& d = Nearest(shadowed, 0.10, 0.30);
  ASSERT_EQ(d.kind, "fuse-14x51");
  for (const Detection& det : details) {
    if (det.object.id == d.id) {
      EXPECT_LT(det.top_share, 0.5);
    }
  }
  EXPECT_GT(d.uncertainty->bound_xy, 0.002);  // beyond the fingers' capture range
  EXPECT_GT(d.uncertainty->bound_xy, (d.position - truth.objects[2].position).norm());
  // Its neighbours, seen whole, stay well within it.
  EXPECT_LT(Nearest(shadowed, 0.30, 0.35).uncertainty->bound_xy, 0.002);
}

TEST(FuseDepthFrames, AveragesPerPixelAndKeepsEdgesOnOneSurface) {
  cv::Mat a(1, 3, CV_32FC1), b(1, 3, CV_32FC1), c(1, 3, CV_32FC1);
  a.at<float>(0) = 1.000f, b.at<float>(0) = 1.002f, c.at<float>(0) = 1.004f;
  // An edge pixel: two frames see the near surface, one the far one.
  a.at<float>(1) = 0.900f, b.at<float>(1) = 0.901f, c.at<float>(1) = 0.950f;
  // Data in one frame of three: too little.
  a.at<float>(2) = 0.8f, b.at<float>(2) = 0.0f, c.at<float>(2) = 0.0f;
  const cv::Mat f = FuseDepthFrames({a, b, c});
  EXPECT_NEAR(f.at<float>(0), 1.002f, 1e-6);
  EXPECT_NEAR(f.at<float>(1), 0.9005f, 1e-6);
  EXPECT_EQ(f.at<float>(2), 0.0f);
  EXPECT_THROW(FuseDepthFrames({a, cv::Mat(2, 3, CV_32FC1)}), Error);
}

TEST(FuseDepthFrames, SeveralFramesGiveTighterStandBounds) {
  const io::Scene truth = FixedScene();
  io::Frame one = Render(truth, 11);
  io::Frame five = one;
  for (std::uint64_t k = 1; k < 5; ++k)
    five.more_depths.push_back(Render(truth, 11 + 100 * k).depth);
  PerceptionSummary s1, s5;
  const io::Scene a = Perceive(one, &s1), b = Perceive(five, &s5);
  EXPECT_LT(s5.plane_sigma, 0.7 * s1.plane_sigma);  // the noise the fit sees
  for (const auto& [x, y] : {std::pair{0.25, -0.10}, {0.00, 0.10}}) {
    const io::SceneObject& d1 = Nearest(a, x, y);
    const io::SceneObject& d5 = Nearest(b, x, y);
    EXPECT_LT(d5.uncertainty->bound_xy, 0.8 * d1.uncertainty->bound_xy) << d1.id;
    EXPECT_LT(d5.uncertainty->bound_yaw, 0.9 * d1.uncertainty->bound_yaw) << d1.id;
  }
}

TEST(Perceive, PointsThatShowNoTrayAreAnError) {
  io::Scene unused;
  EXPECT_THROW(RunPerception(PerceptionOptions{}, ReferenceCell(), io::Points3(0, 3), &unused),
               Error);
  // A camera looking elsewhere: nothing inside the tray volume.
  io::Points3 far = io::Points3::Constant(5000, 3, 3.0);
  try {
    RunPerception(PerceptionOptions{}, ReferenceCell(), far, &unused);
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("tray volume"));
  }
}

TEST(Perceive, OptionsNameTheBadField) {
  PerceptionOptions o;
  o.pose.final_correspondence = 1.0;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_THAT(error, HasSubstr("pose.final_correspondence"));
  io::Scene unused;
  const PerceptionSummary s = RunPerception(o, ReferenceCell(), io::Points3(0, 3), &unused);
  EXPECT_EQ(s.status, PerceptionStatus::kInvalidOptions);
}

// The stage, end to end through files.
class PerceiveStage : public ::testing::Test {
 protected:
  void SetUp() override {
    frame_dir_ = dir_.path() / "frame";
    io::ArtifactWriter w(frame_dir_, io::kFrameKind, false);
    io::WriteFrameFiles(w.PathFor(io::kFrameCameraFile).parent_path(), Render(FixedScene(), 2));
    w.Commit();
  }
  PerceiveStageOptions Options() const {
    PerceiveStageOptions o;
    o.frame_dir = frame_dir_.string();
    o.out_path = dir_ / "detected.json";
    return o;
  }
  std::string ErrorOf(const PerceiveStageOptions& o) const {
    try {
      RunPerceiveStage(o);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  }
  testing::TestDir dir_;
  fs::path frame_dir_;
};

TEST_F(PerceiveStage, FrameAndItsCloudGiveTheSameScene) {
  PerceiveStageOptions o = Options();
  o.debug_png = dir_ / "debug.png";
  EXPECT_EQ(RunPerceiveStage(o).objects, 6);
  const io::Scene from_frame = io::ReadScene(o.out_path, ReferenceCell().catalogue);
  const cv::Mat overlay = cv::imread(o.debug_png, cv::IMREAD_COLOR);
  EXPECT_EQ(overlay.cols, 640);
  // Again, now from the frame's organised world-frame cloud.
  PerceiveStageOptions c = Options();
  c.frame_dir.clear();
  c.cloud_path = (frame_dir_ / io::kFrameCloudFile).string();
  c.out_path = dir_ / "from_cloud.json";
  RunPerceiveStage(c);
  const io::Scene from_cloud = io::ReadScene(c.out_path, ReferenceCell().catalogue);
  const SceneComparison cmp =
      CompareScenes(from_frame, from_cloud, ReferenceCell().catalogue, 1e-4);
  EXPECT_EQ(cmp.kind_correct, 6);
  // The stage does not overwrite unless told to.
  EXPECT_THAT(ErrorOf(o), HasSubstr("already exists"));
}

TEST_F(PerceiveStage, RenderedFramesAreFusedAndTheSceneStatesUncertainties) {
  io::WriteScene(dir_ / "truth.json", FixedScene());
  hw::RenderStageOptions r;
  r.scene_path = dir_ / "truth.json";
  r.out_dir = dir_ / "three";
  r.frames = 3;
  hw::RunRenderStage(r);
  EXPECT_TRUE(fs::exists(dir_.path() / "three" / "depth_3.png"));
  PerceiveStageOptions o = Options();
  o.frame_dir = r.out_dir;
  const PerceptionSummary s = RunPerceiveStage(o);
  EXPECT_EQ(s.frames, 3);
  EXPECT_EQ(s.objects, 6);
  EXPECT_THAT(s.BriefReport(), HasSubstr("3 frames fused"));
  for (const io::SceneObject& d : io::ReadScene(o.out_path, ReferenceCell().catalogue).objects) {
    EXPECT_TRUE(d.uncertainty.has_value()) << d.id;
  }
  r.frames = 0;
  std::string error;
  EXPECT_FALSE(r.IsValid(&error));
  EXPECT_THAT(error, HasSubstr("frames"));
}

TEST_F(PerceiveStage, CorruptOrMismatchedInputsFailClearly) {
  PerceiveStageOptions o = Options();
  fs::remove(frame_dir_ / io::kFrameCameraFile);
  EXPECT_THAT(ErrorOf(o), HasSubstr("camera.json"));

  // A directory that is not a frame artifact.
  fs::remove(frame_dir_ / io::kManifestFileName);
  std::ofstream(frame_dir_ / io::kFrameCameraFile)
      << io::CameraToJson(ReferenceCell().camera).dump();
  EXPECT_THAT(ErrorOf(o), HasSubstr("manifest"));

  PerceiveStageOptions bad_args = Options();
  bad_args.cloud_path = "x.pcd";
  EXPECT_THAT(ErrorOf(bad_args), HasSubstr("exactly one of --frame and --cloud"));

  PerceiveStageOptions empty_cloud = Options();
  empty_cloud.frame_dir.clear();
  empty_cloud.cloud_path = dir_ / "empty.pcd";
  std::ofstream(empty_cloud.cloud_path).close();
  EXPECT_THAT(ErrorOf(empty_cloud), HasSubstr("empty"));
}

TEST_F(PerceiveStage, WrongDepthImagesFailClearly) {
  // A frame with an 8-bit depth image, and one of the wrong size: rebuild it as an artifact so
  // that the readers (not the manifest) catch it.
  for (const bool wrong_type : {true, false}) {
    const fs::path bad = dir_.path() / (wrong_type ? "bad_type" : "bad_size");
    {
      io::ArtifactWriter w(bad, io::kFrameKind, false);
      const fs::path staging = w.PathFor(io::kFrameCameraFile).parent_path();
      io::WriteFrameFiles(staging, Render(io::Scene{}, 1, hw::DepthNoise::kNone));
      const cv::Mat depth = wrong_type ? cv::Mat(480, 640, CV_8UC1, cv::Scalar(9))
                                       : cv::Mat(240, 320, CV_16UC1, cv::Scalar(4500));
      cv::imwrite((staging / io::kFrameDepthFile).string(), depth);
      w.Commit();
    }
    PerceiveStageOptions o = Options();
    o.frame_dir = bad.string();
    EXPECT_THAT(ErrorOf(o),
                HasSubstr(wrong_type ? "must be 16-bit with 1 channel"
                                     : "depth image is 320 x 240, camera.json says 640 x 480"));
  }
  // A frame whose depth is all "no data".
  const fs::path blank = dir_.path() / "blank";
  {
    io::ArtifactWriter w(blank, io::kFrameKind, false);
    const fs::path staging = w.PathFor(io::kFrameCameraFile).parent_path();
    io::WriteFrameFiles(staging, Render(io::Scene{}, 1, hw::DepthNoise::kNone));
    cv::imwrite((staging / io::kFrameDepthFile).string(),
                cv::Mat(480, 640, CV_16UC1, cv::Scalar(0)));
    w.Commit();
  }
  PerceiveStageOptions o = Options();
  o.frame_dir = blank.string();
  EXPECT_THAT(ErrorOf(o), HasSubstr("no valid pixel"));
}

}  // namespace
}  // namespace bodyspace::perception
