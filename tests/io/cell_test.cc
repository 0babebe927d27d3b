#include "io/cell.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "io/atomic_file.h"
#include "io/error.h"
#include "io/json_fields.h"
#include "tests/io/test_dir.h"

namespace bodyspace::io {
namespace {
using ::testing::HasSubstr;
using nlohmann::json;

class CellFile : public ::testing::Test {
 protected:
  void SetUp() override {
    WriteFileAtomic(dir_ / "a.urdf", std::string("<robot name=\"a\"/>"));
    j_ = {{"format", "bodyspace.cell/1"},
          {"name", "test-cell"},
          {"arms",
           {{{"name", "a"},
             {"urdf", "a.urdf"},
             {"base", {{"position", {0.0, -1.0, -0.3}}, {"yaw", 0.0}}},
             {"home", {0.5, 0.5, 0.5, 0.0, 1.0, 0.0}},
             {"working_range",
              {{"lower", {0.0, -0.7, 0.0, -1.5, 0.0, -3.1}}, {"upper", {1.9, 2.0, 2.4, 1.5, 2.0, 3.1}}}}}}},
          {"camera",
           {{"width", 640}, {"height", 480}, {"fx", 525}, {"fy", 525}, {"cx", 319.5}, {"cy", 239.5},
            {"position", {0.15, 0.1, 0.95}},
            {"rotation", {{0, 1, 0}, {1, 0, 0}, {0, 0, -1}}}}}};
  }
  std::string ErrorOf() {
    WriteFileAtomic(dir_ / "cell.json", j_.dump());
    try {
      ReadCellDescription(dir_ / "cell.json");
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  }
  testing::TestDir dir_;
  json j_;
};

TEST_F(CellFile, ReadsAndResolvesUrdfRelativeToTheFile) {
  WriteFileAtomic(dir_ / "cell.json", j_.dump());
  const CellDescription c = ReadCellDescription(dir_ / "cell.json");
  ASSERT_EQ(c.arms.size(), 1u);
  EXPECT_EQ(c.arms[0].urdf, (dir_.path() / "a.urdf").string());
  EXPECT_EQ(c.catalogue.kinds.size(), DefaultCatalogue().kinds.size());
  EXPECT_NEAR(c.camera.world_from_camera.linear()(2, 2), -1.0, 1e-12);
  // Round trip through JSON keeps everything.
  const CellDescription again = CellDescriptionFromJson(CellDescriptionToJson(c), c.source);
  EXPECT_EQ(again.arms[0].work_upper, c.arms[0].work_upper);
  EXPECT_EQ(again.catalogue.kinds.size(), c.catalogue.kinds.size());
}

TEST_F(CellFile, WrongTag) {
  j_["format"] = "bodyspace.cell/0";
  EXPECT_THAT(ErrorOf(), HasSubstr("wrong format tag"));
}

TEST_F(CellFile, NoArms) {
  j_["arms"] = json::array();
  EXPECT_THAT(ErrorOf(), HasSubstr("at least one arm"));
}

TEST_F(CellFile, MissingUrdf) {
  j_["arms"][0]["urdf"] = "missing.urdf";
  EXPECT_THAT(ErrorOf(), HasSubstr("arms[0].urdf: file"));
}

TEST_F(CellFile, HomeOutsideRange) {
  j_["arms"][0]["home"][0] = 2.5;
  EXPECT_THAT(ErrorOf(), HasSubstr("outside the working range"));
}

TEST_F(CellFile, RangeInDegrees) {
  j_["arms"][0]["working_range"]["upper"][2] = 145.0;
  EXPECT_THAT(ErrorOf(), HasSubstr("radians"));
}

TEST_F(CellFile, DuplicateArm) {
  j_["arms"].push_back(j_["arms"][0]);
  EXPECT_THAT(ErrorOf(), HasSubstr("duplicate arm"));
}

TEST_F(CellFile, NotARotation) {
  j_["camera"]["rotation"][0][0] = 2.0;
  EXPECT_THAT(ErrorOf(), HasSubstr("not a rotation matrix"));
}

TEST_F(CellFile, CatalogueStandAcceptsUnknownPart) {
  j_["catalogue"] = {{{"name", "stand"}, {"shape", "box"}, {"length", 0.1}, {"width", 0.05},
                      {"height", 0.04}, {"holes", {{{"x", 0.0}, {"diameter", 0.015}, {"depth", 0.02}}}},
                      {"accepts", "nothing"}}};
  EXPECT_THAT(ErrorOf(), HasSubstr("accepts unknown kind"));
}

TEST(ReferenceCell, PathPointsIntoDataDirectory) {
  EXPECT_THAT(ReferenceCellPath(), HasSubstr("reference_cell/cell.json"));
}

}  // namespace
}  // namespace bodyspace::io
