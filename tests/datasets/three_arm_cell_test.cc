// Nothing downstream may assume two arms: a cell with a third arm on the far side of the tray
// babbles and generates layouts like the reference cell.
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
    nlohmann::json j = io::ReadJsonFile(io::ReferenceCellPath());
    const std::string data = io::DataDirectory() + "/reference_cell/";
    for (auto& arm : j["arms"]) arm["urdf"] = data + arm["urdf"].get<std::string>();
    // A second TX90L beyond the tray's +x edge, turned to face it; j1 = 0 points at the tray.
    nlohmann::json third = j["arms"][1];
    third["name"] = "tx90l_far";
    third["base"] = {{"position", {1.25, 0.10, -0.341}}, {"yaw", M_PI}};
    third["working_range"]["lower"][0] = -0.9;
    third["working_range"]["upper"][0] = 0.9;
    third["home"] = {0.0, 0.3, 1.33, 0.0, 1.49, 0.0};
    j["arms"].push_back(third);
    io::WriteFileAtomic(dir_ / "cell.json", j.dump(2));
    cell_ = std::make_unique<hw::Cell>(hw::Cell::Load(dir_ / "cell.json"));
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
