#include "io/scene.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "io/error.h"

namespace bodyspace::io {
namespace {
using ::testing::HasSubstr;

const char* kGood = R"({"format": "bodyspace.scene/1", "frame": "world", "objects": [
  {"id": "fuse1", "kind": "fuse-14x51", "position": [0.1, 0.2, 0.0], "yaw": 0.0},
  {"id": "stand1", "kind": "stand-3x14", "position": [0.3, -0.1, 0.0], "yaw": 0.5,
   "filled": ["stand1/h2"], "confidence": 0.9, "note": "extra keys are allowed"}]})";

Scene Parse(const std::string& text) {
  std::istringstream in(text);
  return ReadScene(in, DefaultCatalogue(), "scene.json");
}

std::string ErrorOf(const std::string& text) {
  try {
    Parse(text);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return s.replace(pos, from.size(), to);
}

TEST(Scene, ParsesAndRoundTrips) {
  const Scene s = Parse(kGood);
  ASSERT_EQ(s.objects.size(), 2u);
  EXPECT_EQ(s.objects[1].filled, std::vector<std::string>{"stand1/h2"});
  EXPECT_DOUBLE_EQ(*s.objects[1].confidence, 0.9);
  EXPECT_FALSE(s.objects[0].confidence.has_value());
  std::ostringstream out;
  WriteScene(out, s);
  const Scene again = Parse(out.str());
  ASSERT_EQ(again.objects.size(), 2u);
  EXPECT_EQ(again.objects[1].position, s.objects[1].position);
  EXPECT_EQ(again.objects[1].yaw, s.objects[1].yaw);
}

const char* kUncertain = R"({"format": "bodyspace.scene/1", "frame": "world", "objects": [
  {"id": "stand1", "kind": "stand-3x14", "position": [0.3, -0.1, 0.0], "yaw": 0.5,
   "confidence": 0.9, "uncertainty": {"covariance_xy_m2": [4e-8, 1e-8, 9e-8],
   "yaw_variance_rad2": 1e-6, "bound_xy_m": 0.0009, "bound_yaw_rad": 0.004}}]})";

TEST(Scene, UncertaintyRoundTripsAndOldFilesHaveNone) {
  const Scene s = Parse(kUncertain);
  ASSERT_TRUE(s.objects[0].uncertainty.has_value());
  const PoseUncertainty& u = *s.objects[0].uncertainty;
  EXPECT_DOUBLE_EQ(u.covariance_xy(0, 1), 1e-8);
  EXPECT_DOUBLE_EQ(u.covariance_xy(1, 0), 1e-8);
  EXPECT_DOUBLE_EQ(u.bound_xy, 0.0009);
  // An end hole 45 mm out: the centre's bound and what the yaw bound turns it by.
  EXPECT_NEAR(u.BoundAt(-0.045), std::hypot(0.0009, 0.045 * 0.004), 1e-15);
  EXPECT_DOUBLE_EQ(u.BoundAt(0.0), 0.0009);
  std::ostringstream out;
  WriteScene(out, s);
  const Scene again = Parse(out.str());
  ASSERT_TRUE(again.objects[0].uncertainty.has_value());
  EXPECT_EQ(again.objects[0].uncertainty->covariance_xy, u.covariance_xy);
  EXPECT_EQ(again.objects[0].uncertainty->bound_yaw, u.bound_yaw);
  // Files written before the field existed load, without it.
  for (const SceneObject& o : Parse(kGood).objects) EXPECT_FALSE(o.uncertainty.has_value());
}

TEST(Scene, BadUncertaintiesNameTheProblem) {
  EXPECT_THAT(ErrorOf(Replace(kUncertain, "[4e-8, 1e-8, 9e-8]", "[4e-8, 1e-7, 9e-8]")),
              HasSubstr("positive definite"));
  EXPECT_THAT(ErrorOf(Replace(kUncertain, "[4e-8, 1e-8, 9e-8]", "[-4e-8, 0, 9e-8]")),
              HasSubstr("positive definite"));
  EXPECT_THAT(ErrorOf(Replace(kUncertain, "[4e-8, 1e-8, 9e-8]", "[4e-8, 9e-8]")),
              HasSubstr("covariance_xy_m2"));
  EXPECT_THAT(ErrorOf(Replace(kUncertain, "\"bound_xy_m\": 0.0009", "\"bound_xy_m\": -1")),
              HasSubstr("bound_xy_m"));
  EXPECT_THAT(ErrorOf(Replace(kUncertain, ", \"bound_yaw_rad\": 0.004", "")),
              HasSubstr("bound_yaw_rad"));
  EXPECT_THAT(ErrorOf(Replace(kUncertain, "1e-6", "nan")), HasSubstr("scene.json"));
}

TEST(Scene, HolesAreNumberedFromLocalMinusX) {
  const Scene s = Parse(kGood);
  const auto holes = HolesOf(s.objects[1], DefaultCatalogue().Get("stand-3x14"));
  ASSERT_EQ(holes.size(), 3u);
  EXPECT_EQ(holes[0].name, "stand1/h1");
  EXPECT_TRUE(holes[1].filled);
  EXPECT_FALSE(holes[0].filled);
  // h1 lies at local x = -45 mm: rotate by yaw 0.5.
  EXPECT_NEAR(holes[0].top.x(), 0.3 - 0.045 * std::cos(0.5), 1e-12);
  EXPECT_NEAR(holes[0].top.y(), -0.1 - 0.045 * std::sin(0.5), 1e-12);
  EXPECT_NEAR(holes[0].top.z(), 0.040, 1e-12);
}

TEST(Scene, BrokenInputsNameTheProblem) {
  EXPECT_THAT(ErrorOf(""), HasSubstr("empty file"));
  EXPECT_THAT(ErrorOf(std::string(kGood).substr(0, 80)), HasSubstr("invalid JSON"));
  EXPECT_THAT(ErrorOf(Replace(kGood, "bodyspace.scene/1", "bodyspace.scene/2")),
              HasSubstr("wrong format tag"));
  EXPECT_THAT(ErrorOf(Replace(kGood, "\"fuse-14x51\"", "\"fuse-99\"")),
              HasSubstr("unknown object kind \"fuse-99\""));
  EXPECT_THAT(ErrorOf(Replace(kGood, "[0.1, 0.2, 0.0]", "[0.1, 0.2]")),
              HasSubstr("objects[0].position: expected 3 numbers, got 2"));
  EXPECT_THAT(ErrorOf(Replace(kGood, "[0.1, 0.2, 0.0]", "[0.1, \"a\", 0.0]")),
              HasSubstr("not a number"));
  EXPECT_THAT(ErrorOf(Replace(kGood, "[0.1, 0.2, 0.0]", "[100.0, 200.0, 0.0]")),
              HasSubstr("metres"));
  EXPECT_THAT(ErrorOf(Replace(kGood, "\"yaw\": 0.0", "\"yaw\": \"north\"")),
              HasSubstr("objects[0].yaw: expected a number"));
  EXPECT_THAT(ErrorOf(Replace(kGood, "\"id\": \"stand1\"", "\"id\": \"fuse1\"")),
              HasSubstr("duplicate id"));
  EXPECT_THAT(ErrorOf(Replace(kGood, "\"stand1/h2\"", "\"stand1/h7\"")),
              HasSubstr("is not a hole of stand1"));
  EXPECT_THAT(ErrorOf(Replace(kGood, "0.9", "1.5")), HasSubstr("confidence"));
  EXPECT_THAT(ErrorOf(Replace(kGood, "\"frame\": \"world\",", "")), HasSubstr("frame: missing"));
  EXPECT_THAT(ErrorOf(Replace(kGood, "\"kind\": \"fuse-14x51\",", "")),
              HasSubstr("objects[0].kind: missing"));
  EXPECT_THAT(ErrorOf("[1, 2]"), HasSubstr("expected a JSON object"));
}

TEST(Scene, OverlappingObjectsAreRefused) {
  // A fuse 20 mm from the stand's centre lies on the stand.
  EXPECT_THAT(ErrorOf(Replace(kGood, "[0.1, 0.2, 0.0]", "[0.31, -0.1, 0.0]")),
              HasSubstr("\"fuse1\" and \"stand1\" overlap"));
}

TEST(Footprints, RectangleAndDiscGeometry) {
  const Catalogue c = DefaultCatalogue();
  SceneObject stand{"s", "stand-3x14", {0, 0, 0}, 0.0, {}, std::nullopt, std::nullopt};
  SceneObject fuse{"f",          "fuse-14x51", {0.075 + 0.007 + 0.001, 0, 0}, 0.0, {},
                   std::nullopt, std::nullopt};
  EXPECT_FALSE(FootprintsOverlap(stand, c.Get(stand.kind), fuse, c.Get(fuse.kind)));
  EXPECT_TRUE(FootprintsOverlap(stand, c.Get(stand.kind), fuse, c.Get(fuse.kind), 0.003));
  stand.yaw = M_PI / 2;  // now the stand's length runs along y
  EXPECT_FALSE(FootprintsOverlap(stand, c.Get(stand.kind), fuse, c.Get(fuse.kind), 0.003));
  SceneObject stand2{"s2", "stand-3x14", {0.0, 0.06, 0}, 0.0, {}, std::nullopt, std::nullopt};
  stand.yaw = 0.0;
  EXPECT_FALSE(FootprintsOverlap(stand, c.Get(stand.kind), stand2, c.Get(stand2.kind)));
  stand2.yaw = 0.6;  // rotated, its corner reaches into the first
  EXPECT_TRUE(FootprintsOverlap(stand, c.Get(stand.kind), stand2, c.Get(stand2.kind)));
}

}  // namespace
}  // namespace bodyspace::io
