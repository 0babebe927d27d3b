#include "datasets/scene_generator.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <set>
#include <sstream>

#include "io/error.h"

namespace bodyspace::datasets {
namespace {
using ::testing::HasSubstr;

const hw::Cell& ReferenceCell() {
  static const hw::Cell cell = hw::Cell::Load(io::ReferenceCellPath());
  return cell;
}

constexpr int kSeeds = 100;

int Count(const io::Scene& s, const std::string& kind) {
  int n = 0;
  for (const auto& o : s.objects) n += o.kind == kind;
  return n;
}

// Every generated scene is valid for the reader (no overlaps, known kinds) and on the tray.
void ExpectValidOnTray(const hw::Cell& cell, const io::Scene& scene) {
  std::ostringstream out;
  io::WriteScene(out, scene);
  std::istringstream in(out.str());
  EXPECT_NO_THROW(io::ReadScene(in, cell.catalogue(), "generated"));
  for (const auto& o : scene.objects) {
    EXPECT_GE(o.position.x(), cell.tray().min_xy.x());
    EXPECT_LE(o.position.x(), cell.tray().max_xy.x());
    EXPECT_GE(o.position.y(), cell.tray().min_xy.y());
    EXPECT_LE(o.position.y(), cell.tray().max_xy.y());
    EXPECT_EQ(o.position.z(), 0.0);
  }
}

bool Only(const ObjectReach& r, const std::string& arm) {
  return r.arms == std::vector<std::string>{arm} && r.partly.empty();
}

io::Scene Generate(LayoutKind kind, unsigned seed, SceneOptions o = {}) {
  o.kind = kind;
  o.seed = seed;
  io::Scene scene;
  const SceneSummary s = GenerateScene(ReferenceCell(), o, &scene);
  EXPECT_TRUE(s.success) << ToString(kind) << " seed " << seed << ": " << s.message;
  return scene;
}

TEST(SceneKinds, Structured) {
  const hw::Cell& cell = ReferenceCell();
  for (unsigned seed = 1; seed <= kSeeds; ++seed) {
    const io::Scene s = Generate(LayoutKind::kStructured, seed);
    ExpectValidOnTray(cell, s);
    ASSERT_EQ(Count(s, "stand-3x14"), 2);
    ASSERT_EQ(Count(s, "fuse-14x51"), 6);
    std::map<std::string, int> stands, fuses;
    for (const auto& o : s.objects) {
      const ObjectReach r = ReachOf(cell, o);
      ASSERT_EQ(r.arms.size(), 1u) << o.id << " seed " << seed;
      EXPECT_TRUE(r.partly.empty());
      (o.kind == "stand-3x14" ? stands : fuses)[r.arms[0]]++;
    }
    for (const auto& arm : cell.arms()) {
      EXPECT_EQ(stands[arm.name()], 1) << arm.name() << " seed " << seed;
      EXPECT_EQ(fuses[arm.name()], 3) << arm.name() << " seed " << seed;
    }
  }
}

void ExpectEverythingReachable(LayoutKind kind, int stands, int fuses) {
  const hw::Cell& cell = ReferenceCell();
  for (unsigned seed = 1; seed <= kSeeds; ++seed) {
    const io::Scene s = Generate(kind, seed);
    ExpectValidOnTray(cell, s);
    ASSERT_EQ(Count(s, "stand-3x14"), stands);
    ASSERT_EQ(Count(s, "fuse-14x51"), fuses);
    for (const auto& o : s.objects) {
      EXPECT_FALSE(ReachOf(cell, o).arms.empty()) << o.id << " seed " << seed;
    }
  }
}

TEST(SceneKinds, Scattered) { ExpectEverythingReachable(LayoutKind::kScattered, 2, 6); }
TEST(SceneKinds, Redundant) { ExpectEverythingReachable(LayoutKind::kRedundant, 3, 6); }

TEST(SceneKinds, Cooperation) {
  const hw::Cell& cell = ReferenceCell();
  for (unsigned seed = 1; seed <= kSeeds; ++seed) {
    const io::Scene s = Generate(LayoutKind::kCooperation, seed);
    ExpectValidOnTray(cell, s);
    ASSERT_EQ(Count(s, "stand-3x14"), 1);
    ASSERT_EQ(Count(s, "fuse-14x51"), 3);
    for (const auto& o : s.objects) {
      const ObjectReach r = ReachOf(cell, o);
      EXPECT_TRUE(Only(r, o.kind == "stand-3x14" ? "rx130b" : "tx90l")) << o.id << " seed " << seed;
    }
  }
}

TEST(SceneKinds, TwoTypes) {
  const hw::Cell& cell = ReferenceCell();
  for (unsigned seed = 1; seed <= kSeeds; ++seed) {
    const io::Scene s = Generate(LayoutKind::kTwoTypes, seed);
    ExpectValidOnTray(cell, s);
    EXPECT_EQ(Count(s, "stand-3x14"), 1);
    EXPECT_EQ(Count(s, "stand-4x10"), 1);
    EXPECT_EQ(Count(s, "fuse-14x51"), 3);
    EXPECT_EQ(Count(s, "fuse-10x38"), 4);
    for (const auto& o : s.objects) EXPECT_FALSE(ReachOf(cell, o).arms.empty()) << o.id;
  }
}

TEST(SceneKinds, RandomFollowsCounts) {
  SceneOptions o;
  o.counts = {{"fuse-10x38", 5}, {"stand-4x10", 1}, {"fuse-14x51", 2}};
  for (unsigned seed = 1; seed <= kSeeds; ++seed) {
    const io::Scene s = Generate(LayoutKind::kRandom, seed, o);
    ExpectValidOnTray(ReferenceCell(), s);
    EXPECT_EQ(Count(s, "fuse-10x38"), 5);
    EXPECT_EQ(Count(s, "stand-4x10"), 1);
    EXPECT_EQ(Count(s, "fuse-14x51"), 2);
    EXPECT_EQ(Count(s, "stand-3x14"), 0);
  }
}

TEST(SceneKinds, DeterministicAndSeedDependent) {
  const io::Scene a = Generate(LayoutKind::kScattered, 5);
  const io::Scene b = Generate(LayoutKind::kScattered, 5);
  const io::Scene c = Generate(LayoutKind::kScattered, 6);
  EXPECT_EQ(io::SceneToJson(a), io::SceneToJson(b));
  EXPECT_NE(io::SceneToJson(a), io::SceneToJson(c));
}

TEST(SceneKinds, BadRequestsFailWithReasons) {
  SceneOptions o;
  o.kind = LayoutKind::kRandom;
  io::Scene s;
  EXPECT_THAT(GenerateScene(ReferenceCell(), o, &s).message, HasSubstr("at least one object"));
  o.counts = {{"widget", 1}};
  EXPECT_THROW(GenerateScene(ReferenceCell(), o, &s), Error);
  o.counts = {{"stand-3x14", 40}};  // cannot fit on the tray
  o.max_attempts = 300;
  const SceneSummary summary = GenerateScene(ReferenceCell(), o, &s);
  EXPECT_FALSE(summary.success);
  EXPECT_THAT(summary.message, HasSubstr("could not place"));
  EXPECT_THROW(LayoutKindFromString("chaotic"), Error);
}

TEST(Reach, FarFuseIsReachedByNoArm) {
  io::SceneObject far{"f", "fuse-14x51", {1.6, 0.1, 0.0}, 0.0, {}, std::nullopt, std::nullopt};
  io::SceneObject near_tx{"g", "fuse-14x51", {0.1, 0.4, 0.0}, 0.0, {}, std::nullopt, std::nullopt};
  EXPECT_EQ(ReachOf(ReferenceCell(), near_tx).arms, std::vector<std::string>{"tx90l"});
  EXPECT_TRUE(ReachOf(ReferenceCell(), far).arms.empty());
}

}  // namespace
}  // namespace bodyspace::datasets
