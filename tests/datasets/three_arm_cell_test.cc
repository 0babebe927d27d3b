// Nothing downstream may assume two arms: a cell with a third arm on the far side of the tray
// babbles and generates layouts like the reference cell.
#include "tests/hw/three_arm_cell.h"

#include <gtest/gtest.h>

#include "datasets/babbler.h"
#include "datasets/scene_generator.h"
#include "io/atomic_file.h"
#include "io/json_fields.h"
#include "tests/io/test_dir.h"

namespace bodyspace::datasets {
namespace {

class ThreeArmCell : public ::testing::Test {
 protected:
  void SetUp() override {
    cell_ = std::make_unique<hw::Cell>(testing::LoadThreeArmCell(dir_.path() / "cell.json"));
  }
  testing::TestDir dir_;
  std::unique_ptr<hw::Cell> cell_;
};

TEST_F(ThreeArmCell, EveryArmBabbles) {
  ASSERT_EQ(cell_->arms().size(), 3u);
  for (const auto& arm : cell_->arms()) {
    BabbleOptions o;
    o.arm = arm.name();
    o.samples = 150;
    o.show_progress = false;
    io::BabbleLog log;
    const BabbleSummary s = RunBabble(*cell_, o, &log);
    ASSERT_TRUE(s.IsSuccess()) << s.BriefReport();
    EXPECT_EQ(log.size(), 150);
  }
}

TEST_F(ThreeArmCell, LayoutsUseAllArms) {
  SceneOptions o;
  o.kind = LayoutKind::kScattered;
  std::set<std::string> reaching;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    o.seed = seed;
    io::Scene scene;
    const SceneSummary s = GenerateScene(*cell_, o, &scene);
    ASSERT_TRUE(s.success) << s.message;
    for (const auto& obj : scene.objects) {
      const ObjectReach r = ReachOf(*cell_, obj);
      EXPECT_FALSE(r.arms.empty());
      reaching.insert(r.arms.begin(), r.arms.end());
    }
  }
  EXPECT_EQ(reaching.size(), 3u);  // the third arm reaches some of the parts
  o.kind = LayoutKind::kCooperation;
  o.fuse_arm = "tx90l_far";
  o.stand_arm = "rx130b";
  io::Scene scene;
  const SceneSummary s = GenerateScene(*cell_, o, &scene);
  ASSERT_TRUE(s.success) << s.message;
  for (const auto& obj : scene.objects) {
    const ObjectReach r = ReachOf(*cell_, obj);
    ASSERT_EQ(r.arms.size(), 1u);
    EXPECT_EQ(r.arms[0], obj.kind == "stand-3x14" ? "rx130b" : "tx90l_far");
  }
}

}  // namespace
}  // namespace bodyspace::datasets
