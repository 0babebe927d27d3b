#include "datasets/babble_stage.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "io/atomic_file.h"
#include "io/error.h"
#include "io/manifest.h"
#include "io/point_cloud.h"
#include "tests/io/test_dir.h"

namespace bodyspace::datasets {
namespace {
namespace fs = std::filesystem;
using ::testing::HasSubstr;

BabbleStageOptions Options(const std::string& out) {
  BabbleStageOptions o;
  o.babble.arm = "tx90l";
  o.babble.samples = 200;
  o.babble.show_progress = false;
  o.out_dir = out;
  return o;
}

TEST(BabbleStage, WritesAVerifiedArtifact) {
  testing::TestDir dir;
  const auto s = RunBabbleStage(Options(dir / "b"));
  EXPECT_EQ(s.samples, 200);
  const io::Manifest m = io::ReadAndVerifyArtifact(dir / "b", "babble");
  ASSERT_EQ(m.files.size(), 3u);  // babble.csv, babble_points.png, tcp.pcd
  EXPECT_EQ(m.metrics["samples"], 200);
  EXPECT_EQ(m.producer.options["arm"], "tx90l");
  EXPECT_FALSE(m.inputs.empty());
  const io::BabbleLog log = io::ReadBabbleLog(dir / "b/babble.csv");
  const io::Points3 cloud = io::ReadPcd(dir / "b/tcp.pcd");
  ASSERT_EQ(cloud.rows(), log.size());
  EXPECT_LT((cloud - log.tcp).cwiseAbs().maxCoeff(), 1e-6);  // same order, float precision
}

TEST(BabbleStage, RefusesToOverwriteAndLeavesTheOldArtifact) {
  testing::TestDir dir;
  RunBabbleStage(Options(dir / "b"));
  try {
    RunBabbleStage(Options(dir / "b"));
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("--overwrite"));
  }
  io::ReadAndVerifyArtifact(dir / "b", "babble");
}

TEST(BabbleStage, ImportsARecordedLog) {
  testing::TestDir dir;
  RunBabbleStage(Options(dir / "sim"));
  BabbleStageOptions o = Options(dir / "real");
  o.import_csv = dir / "sim/babble.csv";
  const auto s = RunBabbleStage(o);
  EXPECT_EQ(s.samples, 200);
  const io::Manifest m = io::ReadAndVerifyArtifact(dir / "real", "babble");
  EXPECT_EQ(m.metrics["source"], "import");
  EXPECT_EQ(io::ReadFile(dir / "real/babble.csv"), io::ReadFile(dir / "sim/babble.csv"));
}

TEST(BabbleStage, ImportRejectsBrokenLogsAndWritesNothing) {
  testing::TestDir dir;
  io::WriteFileAtomic(dir / "bad.csv", std::string(io::kBabbleColumns) +
                                           "\n0,9.5,0,0,0,0,0,0.1,0.1,0.1,0.1,0.1,0.3\n");
  BabbleStageOptions o = Options(dir / "real");
  o.import_csv = dir / "bad.csv";
  try {
    RunBabbleStage(o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("bad.csv:2"));
  }
  EXPECT_FALSE(fs::exists(dir / "real"));
  // No staging directory is left behind either.
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir.path())) entries += !e.path().empty();
  EXPECT_EQ(entries, 1);
}

TEST(BabbleStage, ImportChecksTheArmsJointLimits) {
  testing::TestDir dir;
  // j2 of the TX90L stops at -130 deg: -2.5 rad is beyond it.
  io::WriteFileAtomic(dir / "bad.csv", std::string(io::kBabbleColumns) +
                                           "\n0,0,-2.5,0,0,0,0,0.1,0.1,0.1,0.1,0.1,0.3\n");
  BabbleStageOptions o = Options(dir / "real");
  o.import_csv = dir / "bad.csv";
  EXPECT_THROW(RunBabbleStage(o), Error);
}

}  // namespace
}  // namespace bodyspace::datasets
