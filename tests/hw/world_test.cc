#include "hw/world.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "datasets/scene_generator.h"

namespace bodyspace::hw {
namespace {
using ::testing::HasSubstr;

constexpr double kDeg = M_PI / 180.0;

// A gripper pose pointing straight down with its TCP at `p`, tilted by `tilt` about world x.
Eigen::Isometry3d Down(const Eigen::Vector3d& p, double tilt = 0.0) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translate(p);
  t.rotate(Eigen::AngleAxisd(M_PI + tilt, Eigen::Vector3d::UnitX()));
  return t;
}

class WorldTest : public ::testing::Test {
 protected:
  WorldTest() : catalogue_(io::DefaultCatalogue()) {
    io::SceneObject fuse;
    fuse.id = "fuse1";
    fuse.kind = "fuse-14x51";
    fuse.position = Eigen::Vector3d(0.10, 0.20, 0.0);
    io::SceneObject fuse2 = fuse;
    fuse2.id = "fuse2";
    fuse2.position = Eigen::Vector3d(0.10, 0.30, 0.0);
    io::SceneObject small = fuse;
    small.id = "small1";
    small.kind = "fuse-10x38";
    small.position = Eigen::Vector3d(0.20, 0.30, 0.0);
    io::SceneObject stand;
    stand.id = "stand1";
    stand.kind = "stand-3x14";
    stand.position = Eigen::Vector3d(0.30, -0.10, 0.0);
    stand.yaw = 0.4;
    stand.filled = {"stand1/h3"};
    scene_.objects = {fuse, fuse2, small, stand};
  }

  World MakeWorld(const WorldOptions& options = {}) const {
    return World(scene_, catalogue_, tray_, 2, options);
  }
  Eigen::Vector3d GraspPoint(const std::string& id) const {
    const io::SceneObject& o = *scene_.Find(id);
    return GraspPointOf(o, catalogue_.Get(o.kind));
  }
  Eigen::Vector3d Insertion(const std::string& hole, const std::string& part_kind) const {
    for (const auto& h : io::HolesOf(*scene_.Find("stand1"), catalogue_.Get("stand-3x14"))) {
      if (h.name == hole) return InsertionPointOf(h, catalogue_.Get(part_kind));
    }
    ADD_FAILURE() << "no hole " << hole;
    return Eigen::Vector3d::Zero();
  }

  io::Catalogue catalogue_;
  io::TrayDescription tray_;
  io::Scene scene_;
};

TEST_F(WorldTest, GeometryAgreesWithTheSceneGenerator) {
  const io::SceneObject& fuse = *scene_.Find("fuse1");
  const io::ObjectKind& kind = catalogue_.Get(fuse.kind);
  EXPECT_EQ(GraspPointOf(fuse, kind), datasets::GraspPoint(fuse, kind));
  const auto holes = io::HolesOf(*scene_.Find("stand1"), catalogue_.Get("stand-3x14"));
  EXPECT_EQ(InsertionPointOf(holes[0], kind), datasets::InsertionPoint(holes[0], kind));
  // 51 mm fuse grasped 10 mm below its top.
  EXPECT_NEAR(GraspPointOf(fuse, kind).z(), 0.041, 1e-12);
}

TEST_F(WorldTest, GraspWithinToleranceCarriesThePart) {
  World w = MakeWorld();
  const Eigen::Vector3d g = GraspPoint("fuse1");
  const WorldAction ok = w.Grasp(0, "fuse1", Down(g + Eigen::Vector3d(0.0015, 0, 0), 2 * kDeg));
  ASSERT_TRUE(ok.ok) << ok.message;
  EXPECT_NEAR(ok.error, 0.0015, 1e-12);
  const int i = w.FindObject("fuse1");
  EXPECT_EQ(w.HeldBy(0), i);
  EXPECT_EQ(w.objects()[i].state, PartState::kHeld);
  // The centring fingers put the part's axis on the gripper's, at the height they closed
  // on it; it keeps that place while carried.
  const Eigen::Vector3d lift(0.05, -0.02, 0.10);
  const Eigen::Isometry3d carried = Down(g + Eigen::Vector3d(0.0015, 0, 0) + lift, 2 * kDeg);
  w.MoveHeld(0, carried);
  const Eigen::Vector3d in_tcp = carried.inverse() * w.objects()[i].Bottom();
  EXPECT_NEAR(in_tcp.head<2>().norm(), 0.0, 1e-12);
  EXPECT_NEAR(in_tcp.z(), 0.041, 1e-4);  // the grasp point 41 mm above the bottom, 2 deg tilt
  // The grooves also turn the part parallel to the gripper, as they close along it: its axis
  // (up) is the TCP's z (down the part), whatever the tilt at the grasp.
  const Eigen::Vector3d axis = w.objects()[i].world_from_object.linear().col(2);
  EXPECT_NEAR((axis + carried.linear().col(2)).norm(), 0.0, 1e-12);
  // A second grasp with a full hand fails; another arm cannot take it either.
  EXPECT_THAT(w.Grasp(0, "fuse2", Down(GraspPoint("fuse2"))).message,
              HasSubstr("already holds fuse1"));
  EXPECT_THAT(w.Grasp(1, "fuse1", Down(g + lift)).message, HasSubstr("held by another arm"));
}

TEST_F(WorldTest, FlatFingersKeepThePartWhereItWasInTheGripper) {
  WorldOptions flat;
  flat.centring_fingers = false;
  World w = MakeWorld(flat);
  const Eigen::Vector3d g = GraspPoint("fuse1");
  ASSERT_TRUE(w.Grasp(0, "fuse1", Down(g + Eigen::Vector3d(0.0015, 0, 0), 2 * kDeg)).ok);
  const Eigen::Vector3d lift(0.05, -0.02, 0.10);
  w.MoveHeld(0, Down(g + Eigen::Vector3d(0.0015, 0, 0) + lift, 2 * kDeg));
  const int i = w.FindObject("fuse1");
  EXPECT_TRUE(w.objects()[i].Bottom().isApprox(Eigen::Vector3d(0.10, 0.20, 0.0) + lift, 1e-12));
}

TEST_F(WorldTest, GraspOutsideToleranceFails) {
  World w = MakeWorld();
  const Eigen::Vector3d g = GraspPoint("fuse1");
  const WorldAction far = w.Grasp(0, "fuse1", Down(g + Eigen::Vector3d(0, 0.0025, 0)));
  EXPECT_FALSE(far.ok);
  EXPECT_THAT(far.message, HasSubstr("2.5 mm from fuse1's grasp point"));
  EXPECT_NEAR(far.error, 0.0025, 1e-12);
  EXPECT_DOUBLE_EQ(far.limit, 0.002);
  const WorldAction tilted = w.Grasp(0, "fuse1", Down(g, 5 * kDeg));
  EXPECT_FALSE(tilted.ok);
  EXPECT_THAT(tilted.message, HasSubstr("from vertical"));
  EXPECT_THAT(w.Grasp(0, "fuse9", Down(g)).message, HasSubstr("no object \"fuse9\""));
  EXPECT_THAT(w.Grasp(0, "stand1", Down(g)).message, HasSubstr("is a stand"));
  // The obstacle standing in a hole the scene lists as filled has no id to grasp by.
  EXPECT_FALSE(w.Grasp(0, "stand1/h3:part", Down(g)).ok);
  EXPECT_EQ(w.HeldBy(0), -1);
}

TEST_F(WorldTest, ReleaseIntoAHoleNeedsTheAxisWithinAMillimetre) {
  World w = MakeWorld();
  const Eigen::Vector3d g = GraspPoint("fuse1");
  ASSERT_TRUE(w.Grasp(0, "fuse1", Down(g)).ok);
  const Eigen::Vector3d in = Insertion("stand1/h2", "fuse-14x51");
  const WorldAction off =
      w.Release(0, "fuse1", "stand1/h2", Down(in + Eigen::Vector3d(0.002, 0, 0)));
  EXPECT_FALSE(off.ok);
  EXPECT_THAT(off.message, HasSubstr("2 mm from stand1/h2's axis (tolerance 1 mm)"));
  EXPECT_EQ(w.HeldBy(0), w.FindObject("fuse1"));  // still in the gripper
  const WorldAction high =
      w.Release(0, "fuse1", "stand1/h2", Down(in + Eigen::Vector3d(0, 0, 0.003)));
  EXPECT_FALSE(high.ok);
  EXPECT_THAT(high.message, HasSubstr("above the floor"));
  EXPECT_THAT(
      w.Release(0, "fuse1", "stand1/h3", Down(Insertion("stand1/h3", "fuse-14x51"))).message,
      HasSubstr("already filled (by the scene)"));
  EXPECT_THAT(w.Release(0, "fuse1", "stand1/h7", Down(in)).message, HasSubstr("no hole"));
  EXPECT_THAT(w.Release(0, "fuse2", "stand1/h2", Down(in)).message,
              HasSubstr("holds fuse1, not fuse2"));

  const WorldAction ok =
      w.Release(0, "fuse1", "stand1/h2", Down(in + Eigen::Vector3d(0, 0.0008, 0)));
  ASSERT_TRUE(ok.ok) << ok.message;
  EXPECT_EQ(w.HeldBy(0), -1);
  const WorldObject& part = w.objects()[w.FindObject("fuse1")];
  EXPECT_EQ(part.state, PartState::kInHole);
  EXPECT_EQ(part.hole, "stand1/h2");
  EXPECT_EQ(w.holes()[w.FindHole("stand1/h2")].part, w.FindObject("fuse1"));
  // The part now stands on the hole's floor, on its axis.
  const auto holes = io::HolesOf(*scene_.Find("stand1"), catalogue_.Get("stand-3x14"));
  EXPECT_TRUE(part.Bottom().isApprox(holes[1].top - Eigen::Vector3d(0, 0, holes[1].depth), 1e-12));
  const io::Scene after = w.AsScene();
  const io::SceneObject* stand = after.Find("stand1");
  ASSERT_NE(stand, nullptr);
  EXPECT_THAT(stand->filled, ::testing::UnorderedElementsAre("stand1/h2", "stand1/h3"));
  EXPECT_EQ(after.Find("fuse1"), nullptr);
  EXPECT_THAT(w.Release(0, "fuse1", "stand1/h1", Down(in)).message, HasSubstr("holds nothing"));
}

TEST_F(WorldTest, ReleaseRefusesTheWrongKindOfStand) {
  World w = MakeWorld();
  ASSERT_TRUE(w.Grasp(1, "small1", Down(GraspPoint("small1"))).ok);
  EXPECT_THAT(
      w.Release(1, "small1", "stand1/h1", Down(Insertion("stand1/h1", "fuse-10x38"))).message,
      HasSubstr("takes fuse-14x51, not fuse-10x38"));
}

TEST_F(WorldTest, PutDownNeedsFreeTrayArea) {
  World w = MakeWorld();
  const Eigen::Vector3d g = GraspPoint("fuse1");
  ASSERT_TRUE(w.Grasp(0, "fuse1", Down(g)).ok);
  const Eigen::Vector3d up(0, 0, 0.041);
  EXPECT_THAT(w.Release(0, "fuse1", "", Down(Eigen::Vector3d(0.10, 0.305, 0) + up)).message,
              HasSubstr("on fuse2"));
  EXPECT_THAT(w.Release(0, "fuse1", "", Down(Eigen::Vector3d(0.60, 0.0, 0) + up)).message,
              HasSubstr("off the tray"));
  EXPECT_THAT(w.Release(0, "fuse1", "", Down(Eigen::Vector3d(0.0, 0.0, 0.01) + up)).message,
              HasSubstr("above the tray surface"));
  const WorldAction ok = w.Release(0, "fuse1", "", Down(Eigen::Vector3d(0.0, 0.0, 0.0005) + up));
  ASSERT_TRUE(ok.ok) << ok.message;
  const io::Scene after = w.AsScene();
  ASSERT_NE(after.Find("fuse1"), nullptr);
  EXPECT_LT(after.Find("fuse1")->position.norm(), 1e-12);
}

TEST_F(WorldTest, PartEnteringAFreeHoleDoesNotTouchTheStand) {
  World w = MakeWorld();
  ASSERT_TRUE(w.Grasp(0, "fuse1", Down(GraspPoint("fuse1"))).ok);
  const int part = w.FindObject("fuse1"), stand = w.FindObject("stand1");
  const Eigen::Vector3d in = Insertion("stand1/h2", "fuse-14x51");
  // Halfway down into the hole, on its axis: free.
  w.MoveHeld(0, Down(in + Eigen::Vector3d(0, 0, 0.01)));
  EXPECT_TRUE(std::isinf(w.PartToObject(part, stand)));
  // 3 mm off the axis at the same height: in the stand's top.
  w.MoveHeld(0, Down(in + Eigen::Vector3d(0.003, 0, 0.01)));
  EXPECT_LT(w.PartToObject(part, stand), 0.0);
  // Pushed through the floor on the axis.
  w.MoveHeld(0, Down(in + Eigen::Vector3d(0, 0, -0.004)));
  EXPECT_NEAR(w.PartToObject(part, stand), -0.004, 1e-9);
  // Above the stand, clear of it.
  w.MoveHeld(0, Down(in + Eigen::Vector3d(0, 0, 0.08)));
  EXPECT_GT(w.PartToObject(part, stand), 0.0);
  EXPECT_GT(w.PartAboveTable(part), 0.0);
  // In the tray.
  w.MoveHeld(0, Down(GraspPoint("fuse1") + Eigen::Vector3d(0, 0, -0.003)));
  EXPECT_NEAR(w.PartAboveTable(part), -0.003, 1e-9);
}

TEST_F(WorldTest, CapsuleDistancesToObjects) {
  const World w = MakeWorld();
  const int fuse = w.FindObject("fuse1"), stand = w.FindObject("stand1");
  // A vertical capsule 20 mm beside the fuse's axis: 20 - 7 - 5 mm apart.
  const Capsule c{Eigen::Vector3d(0.12, 0.20, 0.01), Eigen::Vector3d(0.12, 0.20, 0.04), 0.005};
  EXPECT_NEAR(w.CapsuleToObject(c, fuse), 0.020 - 0.007 - 0.005, 1e-9);
  // Over the stand's centre, 10 mm above its top (40 mm high).
  const Capsule above{Eigen::Vector3d(0.30, -0.10, 0.06), Eigen::Vector3d(0.30, -0.10, 0.08), 0.01};
  EXPECT_NEAR(w.CapsuleToObject(above, stand), 0.010, 1e-9);
  // The obstacle in the scene-filled hole is there too.
  const int filler = w.FindObject("stand1/h3:part");
  ASSERT_GE(filler, 0);
  EXPECT_TRUE(w.objects()[filler].from_filled_hole);
  Eigen::Vector3d centre;
  double radius = 0.0;
  w.BoundingSphere(stand, &centre, &radius);
  EXPECT_GT(radius, 0.075);
}

// A detected object's pose bound comes off its own tolerance only: a release 0.8 mm off passes
// into a hole without a margin and fails into one whose stand is 0.8 mm uncertain there.
TEST_F(WorldTest, PerObjectMarginsNarrowOnlyTheirOwnTolerances) {
  WorldOptions o;
  o.insertion_margins["stand1/h2"] = 0.0008;
  o.grasp_margins["fuse1"] = std::sqrt(0.002 * 0.002 - 0.0005 * 0.0005);
  o.grasp_margins["fuse3"] = 0.0025;
  // In quadrature: the object's error and the TCP's are independent.
  EXPECT_NEAR(o.InsertionToleranceFor("stand1/h2"), 0.0006, 1e-12);
  EXPECT_DOUBLE_EQ(o.InsertionToleranceFor("stand1/h1"), 0.001);
  EXPECT_NEAR(o.GraspToleranceFor("fuse1"), 0.0005, 1e-12);
  EXPECT_DOUBLE_EQ(o.GraspToleranceFor("fuse2"), 0.002);
  EXPECT_EQ(o.GraspToleranceFor("fuse3"), 0.0);  // beyond the capture range
  World w = MakeWorld(o);
  const WorldAction far =
      w.Grasp(0, "fuse1", Down(GraspPoint("fuse1") + Eigen::Vector3d(0.001, 0, 0)));
  EXPECT_FALSE(far.ok);
  EXPECT_THAT(far.message, HasSubstr("tolerance 0.5 mm"));
  ASSERT_TRUE(w.Grasp(0, "fuse1", Down(GraspPoint("fuse1"))).ok);
  const Eigen::Vector3d off(0, 0.0008, 0);
  const WorldAction into_h2 =
      w.Release(0, "fuse1", "stand1/h2", Down(Insertion("stand1/h2", "fuse-14x51") + off));
  EXPECT_FALSE(into_h2.ok);
  EXPECT_THAT(into_h2.message, HasSubstr("(tolerance 0.6 mm)"));
  // The part entering h2 that far off its axis touches the stand; entering h1 it does not.
  const int part = w.FindObject("fuse1"), stand = w.FindObject("stand1");
  w.MoveHeld(0, Down(Insertion("stand1/h2", "fuse-14x51") + off + Eigen::Vector3d(0, 0, 0.01)));
  EXPECT_LT(w.PartToObject(part, stand), 0.0);
  w.MoveHeld(0, Down(Insertion("stand1/h1", "fuse-14x51") + off + Eigen::Vector3d(0, 0, 0.01)));
  EXPECT_GT(w.PartToObject(part, stand), 0.0);
  EXPECT_TRUE(
      w.Release(0, "fuse1", "stand1/h1", Down(Insertion("stand1/h1", "fuse-14x51") + off)).ok);

  std::string error;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.insertion_margins["stand1/h1"] = std::nan("");
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_THAT(error, HasSubstr("insertion_margins[stand1/h1]"));
}

TEST_F(WorldTest, OptionsAreValidated) {
  WorldOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error));
  o.insertion_tolerance = -0.001;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_THAT(error, HasSubstr("insertion_tolerance"));
}

}  // namespace
}  // namespace bodyspace::hw
