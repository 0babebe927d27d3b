#include "learn/space_stage.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "io/error.h"
#include "io/point_cloud.h"
#include "io/space_map_format.h"
#include "learn/space_synthetic.h"

namespace bodyspace::learn {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class TrainSpaceStageTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("train_space_stage_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Cloud(const std::string& name, const Eigen::AlignedBox3d& box, unsigned seed) {
    SyntheticBabbleOptions b;
    b.box = box;
    b.num_points = 3000;
    b.seed = seed;
    const std::string path = (dir_ / name).string();
    io::WritePcd(path, SyntheticBabble(b));
    return path;
  }

  TrainSpaceStageOptions Options(const std::string& cloud, const std::string& out) {
    TrainSpaceStageOptions o;
    o.cloud_path = cloud;
    o.out_dir = (dir_ / out).string();
    o.train.show_progress = false;
    return o;
  }

  fs::path dir_;
};

TEST_F(TrainSpaceStageTest, WritesAVerifiedMapArtifactWithFigures) {
  TrainSpaceStageOptions tx = Options(Cloud("tx.pcd", OriginalTxMapBox(), 1), "tx_map");
  tx.arm = "tx90l";  // placed by the reference cell: its base y goes into the manifest
  const SpaceTrainingSummary s = RunTrainSpaceStage(tx);
  ASSERT_TRUE(s.IsUsable());
  for (const char* f : {"nodes.csv", "edges.mtx", "manifest.json", "map.png", "growth.png"}) {
    EXPECT_TRUE(fs::exists(dir_ / "tx_map" / f)) << f;
  }
  const LoadedSpaceMap loaded = LoadSpaceMapArtifact((dir_ / "tx_map").string());
  EXPECT_EQ(loaded.map.num_neurons(), s.training_metrics.neurons);
  EXPECT_EQ(loaded.arm, "tx90l");
  ASSERT_TRUE(loaded.robot_y.has_value());
  EXPECT_NEAR(*loaded.robot_y, 0.673, 1e-9);
  EXPECT_EQ(loaded.manifest.kind, "space-map");
  EXPECT_EQ(loaded.manifest.metrics["format"], "bodyspace.space-map/1");
  EXPECT_TRUE(loaded.manifest.metrics.contains("coverage_p95_m"));
  EXPECT_TRUE(loaded.manifest.metrics.contains("training_time_s"));

  // The second arm, overlaid on the first: shared-workspace and reward figures.
  TrainSpaceStageOptions rx = Options(Cloud("rx.pcd", OriginalRxMapBox(), 2), "rx_map");
  rx.arm = "rx130b";
  rx.overlay_map = (dir_ / "tx_map").string();
  RunTrainSpaceStage(rx);
  EXPECT_TRUE(fs::exists(dir_ / "rx_map" / "shared_workspace.png"));
  EXPECT_TRUE(fs::exists(dir_ / "rx_map" / "reward.png"));
  const LoadedSpaceMap rx_loaded = LoadSpaceMapArtifact((dir_ / "rx_map").string());
  EXPECT_GT(rx_loaded.manifest.metrics["shared_neurons"].get<int>(), 0);

  // An existing artifact is not replaced without overwrite.
  try {
    RunTrainSpaceStage(tx);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("already exists"));
  }
  tx.overwrite = true;
  EXPECT_NO_THROW(RunTrainSpaceStage(tx));
}

TEST_F(TrainSpaceStageTest, ATamperedArtifactIsRejected) {
  RunTrainSpaceStage(Options(Cloud("a.pcd", OriginalTxMapBox(), 3), "map"));
  std::ofstream(dir_ / "map" / "nodes.csv", std::ios::app) << "0,0,0\n";
  EXPECT_THROW(LoadSpaceMapArtifact((dir_ / "map").string()), Error);
}

TEST_F(TrainSpaceStageTest, BrokenCloudsFailWithAClearMessage) {
  // Empty cloud (PCL will not write one, so by hand).
  std::ofstream(dir_ / "empty.pcd") << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\n"
                                       "TYPE F F F\nCOUNT 1 1 1\nWIDTH 0\nHEIGHT 1\n"
                                       "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 0\nDATA ascii\n";
  try {
    RunTrainSpaceStage(Options((dir_ / "empty.pcd").string(), "m1"));
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("empty.pcd"));
  }
  // NaN points.
  Points3 nan = Points3::Constant(10, 3, 0.05);
  nan(3, 0) = std::nan("");
  io::WritePcd((dir_ / "nan.pcd").string(), nan);
  try {
    RunTrainSpaceStage(Options((dir_ / "nan.pcd").string(), "m2"));
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("NaN"));
  }
  // Nothing in the layer.
  Points3 high = Points3::Constant(10, 3, 0.3);
  io::WritePcd((dir_ / "high.pcd").string(), high);
  try {
    RunTrainSpaceStage(Options((dir_ / "high.pcd").string(), "m3"));
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("no space map"));
  }
  EXPECT_FALSE(fs::exists(dir_ / "m3"));
  // An unknown arm.
  TrainSpaceStageOptions o = Options(Cloud("ok.pcd", OriginalTxMapBox(), 4), "m4");
  o.arm = "ur5";
  try {
    RunTrainSpaceStage(o);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("no arm \"ur5\""));
  }
}

}  // namespace
}  // namespace bodyspace::learn
