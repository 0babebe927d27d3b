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
using nlohmann::json;
using ::testing::HasSubstr;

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
              {{"lower", {0.0, -0.7, 0.0, -1.5, 0.0, -3.1}},
               {"upper", {1.9, 2.0, 2.4, 1.5, 2.0, 3.1}}}}}}},
          {"camera",
           {{"width", 640},
            {"height", 480},
            {"fx", 525},
            {"fy", 525},
            {"cx", 319.5},
            {"cy", 239.5},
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

// Two arms, "b" wired by the cell file; "a" keeps the default wiring.
TEST_F(CellFile, ControllerIoIsReadOverTheDefault) {
  json b = j_["arms"][0];
  b["name"] = "b";
  b["controller_io"] = {{"gripper_output", "FIO-1\\%Q4"},
                        {"peer_inputs", {{"a", {{"board", "FIO-1"}, {"first", 8}}}}}};
  j_["arms"].push_back(b);
  WriteFileAtomic(dir_ / "cell.json", j_.dump());
  const CellDescription c = ReadCellDescription(dir_ / "cell.json");
  EXPECT_FALSE(c.arms[0].controller_io.has_value());
  ASSERT_TRUE(c.arms[1].controller_io.has_value());
  const ControllerIo& io = *c.arms[1].controller_io;
  EXPECT_EQ(io.gripper_output, "FIO-1\\%Q4");
  EXPECT_EQ(io.part_present_input, "BasicIO-1\\%I0");  // the default's
  EXPECT_EQ(BlockLink(io.peer_inputs.at("a"), 15, false), "FIO-1\\%I23");
  EXPECT_EQ(BlockLink(io.step_outputs, 15, true), "BasicIO-2\\%Q15");
  const CellDescription again = CellDescriptionFromJson(CellDescriptionToJson(c), c.source);
  EXPECT_EQ(*again.arms[1].controller_io, io);
  EXPECT_EQ(DefaultControllerIo({"a", "b", "c"}, "a").peer_inputs.at("c").first, 16);

  j_["arms"][1]["controller_io"]["gripper_output"] = "BasicIO-1\\%O0";
  EXPECT_THAT(ErrorOf(), HasSubstr("arms[1].controller_io.gripper_output"));
  j_["arms"][1]["controller_io"]["gripper_output"] = "BasicIO-2\\%Q3";  // a counter output
  EXPECT_THAT(ErrorOf(), HasSubstr("also the gripper's output"));
  j_["arms"][1]["controller_io"]["gripper_output"] = "BasicIO-1\\%Q0";
  j_["arms"][1]["controller_io"]["peer_inputs"] = {{"z", {{"board", "FIO-1"}, {"first", 0}}}};
  EXPECT_THAT(ErrorOf(), HasSubstr("z is not an arm of the cell"));
  j_["arms"][1]["controller_io"].erase("peer_inputs");
  j_["arms"][1]["controller_io"]["gripper"] = "x";
  EXPECT_THAT(ErrorOf(), HasSubstr("unknown field"));
  EXPECT_EQ(ParseIoBlock("BasicIO-2:16"), (IoBlock{"BasicIO-2", 16}));
  EXPECT_FALSE(ParseIoBlock("BasicIO-2").has_value());
  EXPECT_FALSE(ParseIoBlock("2x:1").has_value());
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

// Found by cell_fuzz: a name longer than the file system allows made std::filesystem throw
// its own exception instead of the reader's one line naming the file and the field.
TEST_F(CellFile, UrdfOrPackageNameTooLongIsAnErrorOfTheFile) {
  j_["arms"][0]["urdf"] = std::string(300, 'u') + ".urdf";
  EXPECT_THAT(ErrorOf(), HasSubstr("arms[0].urdf: file"));
  EXPECT_THAT(ErrorOf(), HasSubstr("cannot be accessed"));
  j_["arms"][0]["urdf"] = "a.urdf/inside";  // a file as a directory: simply not there
  EXPECT_THAT(ErrorOf(), HasSubstr("does not exist"));
  j_["arms"][0]["urdf"] = "a.urdf";
  j_["packages"] = {{"p", std::string(300, 'p')}};
  EXPECT_THAT(ErrorOf(), HasSubstr("cannot be accessed"));
  j_["packages"] = {{"p", "a.urdf"}};
  EXPECT_THAT(ErrorOf(), HasSubstr("is not a directory"));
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

TEST_F(CellFile, ToolGripperPackagesAndControllerAreReadAndChecked) {
  std::filesystem::create_directories(dir_ / "share/arm_support");
  j_["packages"] = {{"arm_support", "share/arm_support"}};
  j_["arms"][0]["controller"] = "ros";
  j_["arms"][0]["tool"] = {
      {"mount", "tool0"},
      {"tcp", {{"xyz", {0, 0, 0.2}}, {"rpy", {0, 0, 0}}}},
      {"collision", {{{"name", "palm"}, {"box", {0.1, 0.08, 0.08}}, {"xyz", {0, 0, 0.04}}}}}};
  j_["arms"][0]["gripper"] = {{"opening", 0.08}, {"capture_range", 0.003}};
  ASSERT_EQ(ErrorOf(), "");
  const CellDescription c = ReadCellDescription(dir_ / "cell.json");
  EXPECT_EQ(c.packages.at("arm_support"),
            std::filesystem::path(dir_ / "share/arm_support").string());
  const ArmDescription& a = c.arms[0];
  EXPECT_FALSE(a.HasVal3Controller());
  ASSERT_TRUE(a.tool.has_value());
  EXPECT_NEAR(a.tool->MountFromTcp().translation().z(), 0.2, 1e-12);
  ASSERT_EQ(a.tool->collision.size(), 1u);
  EXPECT_EQ(a.tool->collision[0].kind, ToolShape::Kind::kBox);
  EXPECT_DOUBLE_EQ(a.gripper.opening, 0.08);
  EXPECT_DOUBLE_EQ(a.gripper.finger_offset, 0.025);  // the default PG70's where not given
  // Written and read again, the same.
  const CellDescription again = CellDescriptionFromJson(CellDescriptionToJson(c), c.source);
  EXPECT_EQ(again.arms[0].controller, "ros");
  EXPECT_DOUBLE_EQ(again.arms[0].gripper.capture_range, 0.003);
  EXPECT_EQ(again.arms[0].tool->collision[0].name, "palm");

  j_["arms"][0]["tool"]["tcp"]["xyz"] = {0.05, 0, 0.2};  // off the approach axis
  EXPECT_THAT(ErrorOf(),
              HasSubstr("arms[0].tool.tcp.xyz: the TCP lies 50 mm off its approach axis"));
  j_["arms"][0]["tool"]["tcp"]["xyz"] = {0, 0, 220.0};  // millimetres
  EXPECT_THAT(ErrorOf(), HasSubstr("units must be metres"));
  j_["arms"][0]["tool"]["tcp"]["xyz"] = {0, 0, 0.2};
  j_["arms"][0]["gripper"]["capture_range"] = 2.0;
  EXPECT_THAT(ErrorOf(), HasSubstr("capture_range = 2: must lie in [0, 0.05] m"));
  j_["arms"][0]["gripper"]["capture_range"] = 0.002;
  j_["arms"][0]["controller"] = "kuka_krc4";
  EXPECT_THAT(ErrorOf(), HasSubstr("controller: must be \"staubli_cs8\" or \"ros\""));
  j_["arms"][0]["controller"] = "ros";
  j_["packages"]["missing"] = "nowhere";
  EXPECT_THAT(ErrorOf(), HasSubstr("packages: missing: directory"));
}

// An integer beyond 32 bits used to wrap silently (width 2^32 + 640 read as 640).
TEST_F(CellFile, IntegerBeyondThirtyTwoBits) {
  j_["camera"]["width"] = 4294967936LL;
  EXPECT_THAT(ErrorOf(), HasSubstr("camera.width: integer 4294967936 outside the 32-bit range"));
  j_["camera"]["width"] = 18446744073709551615ULL;
  EXPECT_THAT(ErrorOf(), HasSubstr("outside the 32-bit range"));
}

TEST_F(CellFile, NotARotation) {
  j_["camera"]["rotation"][0][0] = 2.0;
  EXPECT_THAT(ErrorOf(), HasSubstr("not a rotation matrix"));
}

TEST_F(CellFile, CatalogueStandAcceptsUnknownPart) {
  j_["catalogue"] = {{{"name", "stand"},
                      {"shape", "box"},
                      {"length", 0.1},
                      {"width", 0.05},
                      {"height", 0.04},
                      {"holes", {{{"x", 0.0}, {"diameter", 0.015}, {"depth", 0.02}}}},
                      {"accepts", "nothing"}}};
  EXPECT_THAT(ErrorOf(), HasSubstr("accepts unknown kind"));
}

TEST(ReferenceCell, PathPointsIntoDataDirectory) {
  EXPECT_THAT(ReferenceCellPath(), HasSubstr("reference_cell/cell.json"));
}

}  // namespace
}  // namespace bodyspace::io
