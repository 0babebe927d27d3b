#include "plan/uncertainty_screen.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "hw/cell.h"
#include "hw/render.h"
#include "hw/render_stage.h"
#include "perception/perceive.h"

namespace bodyspace::plan {
namespace {
using ::testing::HasSubstr;

const io::CellDescription& ReferenceCell() {
  static const io::CellDescription cell = io::ReadCellDescription(io::ReferenceCellPath());
  return cell;
}

io::SceneObject Object(const std::string& id, const std::string& kind, double x, double y,
                       double bound_xy, double bound_yaw = 0.0) {
  io::SceneObject o;
  o.id = id;
  o.kind = kind;
  o.position = Eigen::Vector3d(x, y, 0.0);
  o.confidence = 0.9;
  if (bound_xy > 0.0) {
    io::PoseUncertainty u;
    u.covariance_xy = std::pow(bound_xy / 3.0, 2) * Eigen::Matrix2d::Identity();
    u.yaw_variance = std::pow(bound_yaw / 2.6, 2);
    u.bound_xy = bound_xy;
    u.bound_yaw = bound_yaw;
    o.uncertainty = u;
  }
  return o;
}

TEST(UncertaintyScreen, RefusesWhatTheBoundsDoNotAllowAndSaysWhy) {
  io::Scene s;
  s.objects = {Object("fuse1", "fuse-14x51", 0.1, 0.3, 0.0023),
               Object("fuse2", "fuse-14x51", 0.2, 0.3, 0.0015),
               Object("fuse3", "fuse-10x38", 0.3, 0.3, 0.0),  // no bound: not screened
               // End holes 45 mm out: 0.5 mm and 45 mm x 0.025 rad in quadrature, 1.23 mm; the
               // middle one 0.5 mm.
               Object("stand1", "stand-3x14", 0.2, -0.1, 0.0005, 0.025)};
  s.objects[3].filled = {"stand1/h3"};
  const UncertaintyScreen screen = ScreenUncertainty(ReferenceCell().catalogue, s, {});
  ASSERT_EQ(screen.refused_parts.size(), 1u);
  EXPECT_EQ(screen.refused_parts[0].part, "fuse1");
  EXPECT_EQ(screen.refused_parts[0].reason,
            "pose uncertain: 2.3 mm at 99 %, capture range 2 mm; look again");
  // h3 holds a fuse already: only h1 is refused.
  ASSERT_EQ(screen.refused_holes.size(), 1u);
  EXPECT_EQ(screen.refused_holes[0].part, "stand1/h1");
  EXPECT_THAT(screen.refused_holes[0].reason, HasSubstr("pose uncertain: 1.2 mm at 99 %"));
  EXPECT_THAT(screen.refused_holes[0].reason, HasSubstr("insertion play 1 mm; look again"));

  AssemblyProblem problem;
  screen.ApplyTo(&problem);
  EXPECT_TRUE(problem.Excluded("tx90l", "fuse1"));
  EXPECT_FALSE(problem.Excluded("tx90l", "fuse2"));
  EXPECT_TRUE(problem.ExcludedPlacement("rx130b", "fuse2", "stand1/h1"));
  EXPECT_FALSE(problem.ExcludedPlacement("rx130b", "fuse2", "stand1/h2"));
}

TEST(UncertaintyScreen, MarginsAreEachDetectedObjectsOwnBound) {
  io::Scene s;
  s.objects = {Object("fuse1", "fuse-14x51", 0.1, 0.3, 0.0012),
               Object("fuse2", "fuse-14x51", 0.2, 0.3, 0.0),
               Object("stand1", "stand-3x14", 0.2, -0.1, 0.0005, 0.01)};
  hw::SimOptions sim;
  SetDetectionMargins(ReferenceCell().catalogue, s, 0.003, &sim);
  EXPECT_DOUBLE_EQ(sim.object_margins.at("fuse1"), 0.0012);
  EXPECT_DOUBLE_EQ(sim.object_margins.at("fuse2"), 0.003);  // no bound: the fallback
  // The stand's farthest corner, 79 mm out, turned by its yaw bound.
  EXPECT_NEAR(sim.object_margins.at("stand1"), std::hypot(0.0005, std::hypot(0.075, 0.025) * 0.01),
              1e-12);
  std::string error;
  EXPECT_TRUE(sim.IsValid(&error)) << error;
  // A true layout (no confidences): no margins.
  for (io::SceneObject& o : s.objects) o.confidence.reset();
  hw::SimOptions truth;
  SetDetectionMargins(ReferenceCell().catalogue, s, 0.003, &truth);
  EXPECT_TRUE(truth.object_margins.empty());
  truth.object_margins["x"] = -1.0;
  EXPECT_FALSE(truth.IsValid(&error));
  EXPECT_THAT(error, HasSubstr("object_margins[x]"));
}

// What the bound leaves of the tolerance decides, not the bound alone: an end hole 0.95 mm
// uncertain fits the 1 mm play but leaves the arm too little of it.
TEST(UncertaintyScreen, AHoleWhoseBoundLeavesTheArmTooLittleIsRefused) {
  io::Scene s;
  s.objects = {Object("stand1", "stand-3x14", 0.2, -0.1, 0.0003, 0.021)};
  const UncertaintyScreen screen = ScreenUncertainty(ReferenceCell().catalogue, s, {});
  // Both end holes, 0.99 mm uncertain, leave 0.13 mm; the middle one, 0.3 mm, is kept.
  ASSERT_EQ(screen.refused_holes.size(), 2u);
  EXPECT_THAT(screen.refused_holes[0].reason,
              HasSubstr("insertion play 1 mm leaves the arm under 0.2 mm; look again"));
  hw::WorldOptions narrower;
  narrower.insertion_tolerance = 0.0003;  // what a 0.7 mm belief error leaves
  EXPECT_EQ(ScreenUncertainty(ReferenceCell().catalogue, s, narrower).refused_holes.size(), 3u);
}

// The bounds also come off the verification's tolerances, per part and per hole, and the
// planner is told what is left.
TEST(UncertaintyScreen, BoundsNarrowEachObjectsOwnTolerances) {
  io::Scene s;
  s.objects = {Object("fuse1", "fuse-14x51", 0.1, 0.3, 0.0012),
               Object("fuse2", "fuse-14x51", 0.2, 0.3, 0.0),
               Object("stand1", "stand-3x14", 0.2, -0.1, 0.0003, 0.01)};
  hw::SimOptions sim;
  SetDetectionMargins(ReferenceCell().catalogue, s, 0.003, &sim);
  // In quadrature with the tolerance: 2 mm less 1.2 mm leaves 1.6 mm.
  EXPECT_NEAR(sim.world.GraspToleranceFor("fuse1"), 0.0016, 1e-12);
  EXPECT_DOUBLE_EQ(sim.world.GraspToleranceFor("fuse2"), 0.002);  // no bound
  // Middle hole at the centre: the position bound; end holes 45 mm out: its yaw too.
  EXPECT_NEAR(sim.world.InsertionToleranceFor("stand1/h2"), std::sqrt(1e-6 - 0.09e-6), 1e-12);
  const double end = std::hypot(0.0003, 0.045 * 0.01);
  EXPECT_NEAR(sim.world.InsertionToleranceFor("stand1/h1"), std::sqrt(1e-6 - end * end), 1e-7);
  std::string error;
  EXPECT_TRUE(sim.IsValid(&error)) << error;
  AssemblyProblem problem;
  SetTolerances(ReferenceCell().catalogue, s, sim.world, &problem);
  EXPECT_DOUBLE_EQ(problem.grasp_tolerances.at("fuse1"), sim.world.GraspToleranceFor("fuse1"));
  EXPECT_DOUBLE_EQ(problem.insertion_tolerances.at("stand1/h1"),
                   sim.world.InsertionToleranceFor("stand1/h1"));
  EXPECT_EQ(problem.insertion_tolerances.size(), 3u);
}

// A fuse the camera sees little of (its wall shadowed, most of its top missing): perception says
// it is uncertain and the planner refuses it with the reason, while its neighbour seen whole is
// kept.
TEST(UncertaintyScreen, AShadowedFuseIsRefused) {
  io::Scene truth;
  truth.objects = {Object("fuse1", "fuse-14x51", 0.10, 0.30, 0.0),
                   Object("fuse2", "fuse-14x51", 0.25, 0.20, 0.0)};
  for (io::SceneObject& o : truth.objects) o.confidence.reset();
  hw::RenderOptions ro;
  ro.seed = 3;
  io::Frame frame;
  ASSERT_TRUE(
      hw::RenderScene(ro, hw::SceneMeshOptions{}, ReferenceCell(), truth, {}, &frame).IsSuccess());
  // Five frames, as the pipeline renders: one frame's bound on a fuse seen whole is near the
  // capture range already.
  for (int k = 2; k <= 5; ++k) {
    hw::RenderOptions more = ro;
    more.seed = hw::FrameSeed(ro.seed, k);
    io::Frame next;
    ASSERT_TRUE(hw::RenderScene(more, hw::SceneMeshOptions{}, ReferenceCell(), truth, {}, &next)
                    .IsSuccess());
    frame.more_depths.push_back(next.depth);
  }
  const io::Points3 all = perception::FramePoints(frame);
  // fuse1's wall in the projector's shadow and two thirds of its top unseen.
  std::vector<Eigen::Index> rows;
  int k = 0;
  for (Eigen::Index i = 0; i < all.rows(); ++i) {
    const bool on_fuse1 =
        all(i, 2) > 0.002 && std::hypot(all(i, 0) - 0.10, all(i, 1) - 0.30) < 0.012;
    if (on_fuse1 && (all(i, 2) < 0.047 || k++ % 3 != 0)) continue;
    rows.push_back(i);
  }
  io::Points3 seen_points(static_cast<Eigen::Index>(rows.size()), 3);
  for (std::size_t r = 0; r < rows.size(); ++r)
    seen_points.row(static_cast<Eigen::Index>(r)) = all.row(rows[r]);
  io::Scene seen;
  ASSERT_TRUE(perception::RunPerception(perception::PerceptionOptions{}, ReferenceCell(),
                                        seen_points, &seen)
                  .IsSuccess());
  ASSERT_EQ(seen.objects.size(), 2u);
  const UncertaintyScreen screen = ScreenUncertainty(ReferenceCell().catalogue, seen, {});
  ASSERT_EQ(screen.refused_parts.size(), 1u);
  const io::SceneObject* refused = seen.Find(screen.refused_parts[0].part);
  ASSERT_NE(refused, nullptr);
  EXPECT_LT((refused->position - truth.objects[0].position).norm(), 0.01);
  EXPECT_THAT(screen.refused_parts[0].reason, HasSubstr("pose uncertain: "));
  EXPECT_THAT(screen.refused_parts[0].reason,
              HasSubstr(" mm at 99 %, capture range 2 mm; look again"));
}

}  // namespace
}  // namespace bodyspace::plan
