#include "hw/scene_matching.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "hw/cell.h"

namespace bodyspace::hw {
namespace {

io::SceneObject Object(const std::string& id, const std::string& kind, double x, double y) {
  io::SceneObject o;
  o.id = id;
  o.kind = kind;
  o.position = Eigen::Vector3d(x, y, 0.0);
  return o;
}

TEST(SceneMatching, TrueObjectsTakeTheIdsOfTheirDetectionsWithinAKind) {
  const Cell cell = Cell::Load();
  io::Scene truth, detected;
  truth.objects = {
      Object("fuse1", "fuse-14x51", 0.10, 0.10), Object("fuse2", "fuse-14x51", 0.20, 0.10),
      Object("stand1", "stand-3x14", 0.10, -0.10), Object("fuse3", "fuse-14x51", 0.40, 0.40)};
  truth.objects[2].filled = {"stand1/h2"};
  // The detector numbered them otherwise, 2 mm off, and saw a fuse where there is none.
  detected.objects = {
      Object("fuse1", "fuse-14x51", 0.202, 0.10), Object("fuse2", "fuse-14x51", 0.10, 0.098),
      Object("stand7", "stand-3x14", 0.101, -0.10), Object("fuse3", "fuse-14x51", -0.10, 0.30)};
  const SceneMatch m = MatchToPlannedScene(truth, detected, cell.catalogue());
  ASSERT_EQ(m.truth_as_planned.objects.size(), 4u);
  EXPECT_EQ(m.truth_as_planned.objects[0].id, "fuse2");  // at (0.10, 0.10), seen as fuse2
  EXPECT_EQ(m.truth_as_planned.objects[1].id, "fuse1");
  EXPECT_EQ(m.truth_as_planned.objects[2].id, "stand7");
  EXPECT_THAT(m.truth_as_planned.objects[2].filled, ::testing::ElementsAre("stand7/h2"));
  // The unseen true fuse3 must not take the phantom detection's id.
  EXPECT_EQ(m.truth_as_planned.objects[3].id, "fuse3_unseen");
  EXPECT_THAT(m.unseen, ::testing::ElementsAre("fuse3"));
  EXPECT_THAT(m.phantoms, ::testing::ElementsAre("fuse3"));
  ASSERT_EQ(m.distances.size(), 3u);
  for (double d : m.distances) EXPECT_LE(d, 0.0021);
  // Positions stay the true ones.
  EXPECT_DOUBLE_EQ(m.truth_as_planned.objects[0].position.x(), 0.10);
}

TEST(SceneMatching, AnotherKindOrTooFarIsNoMatch) {
  const Cell cell = Cell::Load();
  io::Scene truth, detected;
  truth.objects = {Object("a", "fuse-14x51", 0.10, 0.10)};
  detected.objects = {Object("b", "fuse-10x38", 0.10, 0.10), Object("c", "fuse-14x51", 0.13, 0.10)};
  const SceneMatch m = MatchToPlannedScene(truth, detected, cell.catalogue(), 0.02);
  EXPECT_EQ(m.truth_as_planned.objects[0].id, "a");
  EXPECT_THAT(m.unseen, ::testing::ElementsAre("a"));
  EXPECT_EQ(m.phantoms.size(), 2u);
}

}  // namespace
}  // namespace bodyspace::hw
