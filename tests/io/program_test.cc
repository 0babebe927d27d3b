#include "io/program.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <sstream>

#include "io/error.h"
#include "io/scene.h"
#include "tests/io/test_dir.h"

namespace bodyspace::io {
namespace {
using ::testing::AllOf;
using ::testing::HasSubstr;

// Two arms: rx130b moves, grasps, moves, releases into a hole, moves, puts the part down again
// (a relocation); tx90l waits for rx130b's first move. Joint steps of 0.01 rad (< 1 deg).
const char* kGood = R"({"format": "bodyspace.program/1", "cell": "reference-cell",
 "scene_sha256": "0123456789abcdef0123456789abcdef0123456789abcdef0123456789abcdef",
 "arms": [
  {"name": "rx130b", "joint_names": ["j1", "j2", "j3", "j4", "j5", "j6"],
   "home": [0.5, 0.6, 1.0, 0.0, 1.4, 0.0],
   "steps": [
    {"index": 0, "type": "move", "t_start": 0.0, "t_end": 0.2,
     "trajectory": {"t": [0.0, 0.1, 0.2],
                    "q": [[0.5, 0.6, 1.0, 0.0, 1.4, 0.0], [0.51, 0.6, 1.0, 0.0, 1.4, 0.0],
                          [0.52, 0.6, 1.0, 0.0, 1.4, 0.0]]}},
    {"index": 1, "type": "grasp", "t_start": 0.2, "t_end": 0.7, "object": "fuse1",
     "tcp": [0.1, 0.2, 0.041]},
    {"index": 2, "type": "move", "t_start": 0.7, "t_end": 0.8,
     "trajectory": {"t": [0.7, 0.8],
                    "q": [[0.52, 0.6, 1.0, 0.0, 1.4, 0.0], [0.52, 0.61, 1.0, 0.0, 1.4, 0.0]]}},
    {"index": 3, "type": "release", "t_start": 0.8, "t_end": 1.3, "object": "fuse1",
     "hole": "stand1/h2", "tcp": [0.3, -0.1, 0.056]},
    {"index": 4, "type": "grasp", "t_start": 1.3, "t_end": 1.8, "object": "fuse1",
     "tcp": [0.3, -0.1, 0.056]},
    {"index": 5, "type": "release", "t_start": 1.8, "t_end": 2.3, "object": "fuse1",
     "hole": null, "tcp": [0.3, -0.1, 0.056]}]},
  {"name": "tx90l", "joint_names": ["j1", "j2", "j3", "j4", "j5", "j6"],
   "home": [-0.5, 0.3, 1.3, 0.0, 1.5, 0.0],
   "steps": [
    {"index": 0, "type": "wait", "t_start": 0.0, "t_end": 0.2, "for": {"arm": "rx130b", "step": 0}}]}]})";

Program Parse(const std::string& text) {
  std::istringstream in(text);
  return ReadProgram(in, "program.json");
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
  if (pos == std::string::npos) return s;
  return s.replace(pos, from.size(), to);
}

TEST(Program, ParsesEveryStepType) {
  const Program p = Parse(kGood);
  ASSERT_EQ(p.arms.size(), 2u);
  EXPECT_EQ(p.cell, "reference-cell");
  const ArmProgram& rx = p.arms[0];
  ASSERT_EQ(rx.steps.size(), 6u);
  EXPECT_EQ(rx.steps[0].type, StepType::kMove);
  EXPECT_EQ(rx.steps[0].trajectory.q.size(), 3u);
  EXPECT_DOUBLE_EQ(rx.steps[0].trajectory.q[2][0], 0.52);
  EXPECT_EQ(rx.steps[1].type, StepType::kGrasp);
  EXPECT_EQ(rx.steps[1].object, "fuse1");
  EXPECT_DOUBLE_EQ(rx.steps[1].tcp.z(), 0.041);
  EXPECT_EQ(rx.steps[3].hole.value_or(""), "stand1/h2");
  EXPECT_FALSE(rx.steps[5].hole.has_value());  // null: put down on the tray
  const ProgramStep& wait = p.arms[1].steps[0];
  EXPECT_EQ(wait.type, StepType::kWait);
  EXPECT_EQ(wait.wait_arm, "rx130b");
  EXPECT_EQ(wait.wait_step, 0);
  EXPECT_DOUBLE_EQ(p.Makespan(), 2.3);
  EXPECT_EQ(p.ArmIndex("tx90l"), 1);
  EXPECT_EQ(p.Find("ur5"), nullptr);
  EXPECT_DOUBLE_EQ(rx.ConfigurationAfter(-1)[0], 0.5);
  EXPECT_DOUBLE_EQ(rx.ConfigurationAfter(1)[0], 0.52);
  EXPECT_DOUBLE_EQ(rx.ConfigurationAfter(5)[1], 0.61);
}

TEST(Program, RoundTripsExactly) {
  Program p = Parse(kGood);
  // Numbers that do not print short must come back bit for bit.
  p.arms[0].steps[0].trajectory.q[1][0] = 0.5 + 1.0 / 3.0 * 0.03;
  std::ostringstream out;
  WriteProgram(out, p);
  const Program again = Parse(out.str());
  ASSERT_EQ(again.arms.size(), p.arms.size());
  for (std::size_t a = 0; a < p.arms.size(); ++a) {
    ASSERT_EQ(again.arms[a].steps.size(), p.arms[a].steps.size());
    EXPECT_EQ(again.arms[a].home, p.arms[a].home);
    for (std::size_t k = 0; k < p.arms[a].steps.size(); ++k) {
      const ProgramStep& x = p.arms[a].steps[k];
      const ProgramStep& y = again.arms[a].steps[k];
      EXPECT_EQ(x.type, y.type);
      EXPECT_EQ(x.t_start, y.t_start);
      EXPECT_EQ(x.t_end, y.t_end);
      EXPECT_EQ(x.trajectory.t, y.trajectory.t);
      EXPECT_EQ(x.trajectory.q, y.trajectory.q);
      EXPECT_EQ(x.object, y.object);
      EXPECT_EQ(x.hole, y.hole);
      EXPECT_EQ(x.tcp, y.tcp);
      EXPECT_EQ(x.wait_arm, y.wait_arm);
      EXPECT_EQ(x.wait_step, y.wait_step);
    }
  }
}

TEST(Program, FileWriterIsAtomicAndReaderNamesTheFile) {
  testing::TestDir dir;
  const std::string path = dir / "program.json";
  WriteProgram(path, Parse(kGood));
  EXPECT_EQ(ReadProgram(path).arms.size(), 2u);
  try {
    ReadProgram(dir / "missing.json");
    FAIL() << "no error for a missing file";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("missing.json"));
  }
}

TEST(Program, WriterRefusesABrokenProgram) {
  Program p = Parse(kGood);
  p.arms[0].steps[2].t_start = 0.75;  // a gap
  std::ostringstream out;
  EXPECT_THROW(WriteProgram(out, p), Error);
  EXPECT_TRUE(out.str().empty());
}

struct BrokenCase {
  const char* name;
  const char* from;
  const char* to;
  std::vector<const char*> expected;  // substrings of the error
};

class BrokenProgram : public ::testing::TestWithParam<BrokenCase> {};

TEST_P(BrokenProgram, FailsWithAClearMessage) {
  const BrokenCase& c = GetParam();
  const std::string error = ErrorOf(Replace(kGood, c.from, c.to));
  ASSERT_FALSE(error.empty()) << c.name << ": accepted";
  EXPECT_THAT(error, HasSubstr("program.json")) << error;
  for (const char* e : c.expected) EXPECT_THAT(error, HasSubstr(e)) << c.name;
}

INSTANTIATE_TEST_SUITE_P(
    Rules, BrokenProgram,
    ::testing::Values(
        BrokenCase{
            "format tag", "bodyspace.program/1", "bodyspace.program/2", {"format", "program/1"}},
        BrokenCase{"syntax",
                   "\"cell\": \"reference-cell\",",
                   "\"cell\": \"reference-cell\" ",
                   {"invalid JSON"}},
        BrokenCase{"digest",
                   "0123456789abcdef0123456789abcdef0123456789abcdef0123456789abcdef",
                   "0123",
                   {"scene_sha256", "64"}},
        BrokenCase{"empty cell", "\"cell\": \"reference-cell\"", "\"cell\": \"\"", {"cell"}},
        BrokenCase{"joint names",
                   "[\"j1\", \"j2\", \"j3\", \"j4\", \"j5\", \"j6\"]",
                   "[\"j1\", \"j2\", \"j3\", \"j4\", \"j5\"]",
                   {"arms[0].joint_names", "6 names"}},
        BrokenCase{"duplicate joint",
                   "[\"j1\", \"j2\", \"j3\", \"j4\", \"j5\", \"j6\"]",
                   "[\"j1\", \"j2\", \"j3\", \"j4\", \"j5\", \"j5\"]",
                   {"twice"}},
        BrokenCase{"home size",
                   "\"home\": [0.5, 0.6, 1.0, 0.0, 1.4, 0.0]",
                   "\"home\": [0.5, 0.6, 1.0, 0.0, 1.4]",
                   {"arms[0].home", "6 joint angles"}},
        BrokenCase{"index",
                   "{\"index\": 2, \"type\": \"move\"",
                   "{\"index\": 7, \"type\": \"move\"",
                   {"arms[0].steps[2].index", "expected 2"}},
        BrokenCase{"unknown type",
                   "\"type\": \"grasp\"",
                   "\"type\": \"pick\"",
                   {"steps[1].type", "unknown step type \"pick\""}},
        BrokenCase{"gap between steps",
                   "\"t_start\": 0.7, \"t_end\": 0.8",
                   "\"t_start\": 0.75, \"t_end\": 0.8",
                   {"steps[2]", "contiguous"}},
        BrokenCase{"end before start",
                   "\"t_start\": 0.2, \"t_end\": 0.7",
                   "\"t_start\": 0.2, \"t_end\": 0.1",
                   {"steps[1].t_end", "before t_start"}},
        BrokenCase{"negative start",
                   "{\"index\": 0, \"type\": \"wait\", \"t_start\": 0.0",
                   "{\"index\": 0, \"type\": \"wait\", \"t_start\": -1.0",
                   {"arms[1].steps[0].t_start"}},
        BrokenCase{"joint step over 1 deg",
                   "[0.51, 0.6, 1.0, 0.0, 1.4, 0.0]",
                   "[0.53, 0.6, 1.0, 0.0, 1.4, 0.0]",
                   {"steps[0].trajectory.q[1]", "joint j1 moves", "at most 1 deg"}},
        BrokenCase{"not still during grasp",
                   "\"q\": [[0.52, 0.6, 1.0, 0.0, 1.4, 0.0], [0.52, 0.61",
                   "\"q\": [[0.525, 0.6, 1.0, 0.0, 1.4, 0.0], [0.52, 0.61",
                   {"steps[2].trajectory.q[0]", "the arm stands at", "still during grasp"}},
        BrokenCase{"not starting at home",
                   "[[0.5, 0.6, 1.0, 0.0, 1.4, 0.0], [0.51",
                   "[[0.505, 0.6, 1.0, 0.0, 1.4, 0.0], [0.51",
                   {"steps[0].trajectory.q[0]", "j1"}},
        BrokenCase{"time not increasing",
                   "\"t\": [0.0, 0.1, 0.2]",
                   "\"t\": [0.0, 0.2, 0.2]",
                   {"trajectory.t[2]", "strictly"}},
        BrokenCase{"trajectory ends early",
                   "\"t\": [0.0, 0.1, 0.2]",
                   "\"t\": [0.0, 0.1, 0.15]",
                   {"trajectory.t[2]", "the step ends at"}},
        BrokenCase{"one sample",
                   "\"t\": [0.7, 0.8],\n                    \"q\": [[0.52, 0.6, 1.0, 0.0, 1.4, "
                   "0.0], [0.52, 0.61, 1.0, 0.0, 1.4, 0.0]]",
                   "\"t\": [0.7],\n                    \"q\": [[0.52, 0.6, 1.0, 0.0, 1.4, 0.0]]",
                   {"steps[2].trajectory.t", "two samples"}},
        BrokenCase{"sample count",
                   "[0.52, 0.6, 1.0, 0.0, 1.4, 0.0]]}},\n    {\"index\": 1",
                   "[0.52, 0.6, 1.0, 0.0, 1.4, 0.0], [0.52, 0.6, 1.0, 0.0, 1.4, 0.0]]}},\n    "
                   "{\"index\": 1",
                   {"trajectory.q", "4 samples for 3 times"}},
        BrokenCase{"sample of five joints",
                   "[0.51, 0.6, 1.0, 0.0, 1.4, 0.0]",
                   "[0.51, 0.6, 1.0, 0.0, 1.4]",
                   {"trajectory.q[1]", "6 joint angles"}},
        BrokenCase{"field of another type",
                   "\"type\": \"grasp\", \"t_start\": 0.2, \"t_end\": 0.7,",
                   "\"type\": \"grasp\", \"t_start\": 0.2, \"t_end\": 0.7, \"for\": {},",
                   {"steps[1].for", "a grasp step has no \"for\""}},
        BrokenCase{"grasp without object",
                   "\"object\": \"fuse1\",\n     \"tcp\": [0.1",
                   "\"object\": \"\",\n     \"tcp\": [0.1",
                   {"steps[1].object"}},
        BrokenCase{"tcp size",
                   "\"tcp\": [0.1, 0.2, 0.041]",
                   "\"tcp\": [0.1, 0.2]",
                   {"steps[1].tcp", "3 numbers"}},
        BrokenCase{"tcp in millimetres",
                   "\"tcp\": [0.1, 0.2, 0.041]",
                   "\"tcp\": [100, 200, 41]",
                   {"steps[1].tcp", "metres"}},
        BrokenCase{"hole missing", "\"hole\": null, ", "", {"steps[5].hole", "missing", "null"}},
        BrokenCase{"hole name",
                   "\"hole\": \"stand1/h2\"",
                   "\"hole\": \"stand1-2\"",
                   {"steps[3].hole", "not a hole name"}},
        BrokenCase{"hole type", "\"hole\": \"stand1/h2\"", "\"hole\": 2", {"steps[3].hole"}},
        BrokenCase{"wait for unknown arm",
                   "\"for\": {\"arm\": \"rx130b\"",
                   "\"for\": {\"arm\": \"ur5\"",
                   {"arms[1].steps[0].for.arm", "\"ur5\" is not an arm"}},
        BrokenCase{"wait for itself",
                   "\"for\": {\"arm\": \"rx130b\"",
                   "\"for\": {\"arm\": \"tx90l\"",
                   {"for.arm", "itself"}},
        BrokenCase{"wait for a missing step",
                   "\"step\": 0}",
                   "\"step\": 6}",
                   {"for.step", "not a step of rx130b", "it has 6"}},
        BrokenCase{
            "duplicate arm", "{\"name\": \"tx90l\"", "{\"name\": \"rx130b\"", {"appears twice"}},
        BrokenCase{
            "no arms", "\"arms\": [", "\"arms\": [], \"x\": [", {"arms", "at least one arm"}}),
    [](const ::testing::TestParamInfo<BrokenCase>& info) {
      std::string n = info.param.name;
      for (char& c : n) c = std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
      return n;
    });

TEST(Program, ValidateRejectsNonFiniteNumbersBuiltInMemory) {
  Program p = Parse(kGood);
  p.arms[0].steps[0].trajectory.q[1][3] = std::nan("");
  try {
    ValidateProgram(p, "planner output");
    FAIL() << "NaN accepted";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("planner output"), HasSubstr("steps[0].trajectory.q[1]"),
                                HasSubstr("not finite")));
  }
  p = Parse(kGood);
  p.arms[0].steps[1].tcp.x() = std::numeric_limits<double>::infinity();
  EXPECT_THROW(ValidateProgram(p, "planner output"), Error);
}

TEST(Program, SceneDigestIgnoresFormatting) {
  const Catalogue catalogue = DefaultCatalogue();
  Scene scene;
  SceneObject fuse;
  fuse.id = "fuse1";
  fuse.kind = "fuse-14x51";
  fuse.position = Eigen::Vector3d(0.1 + 1.0 / 3.0, 0.2, 0.0);
  scene.objects.push_back(fuse);
  std::ostringstream pretty;
  WriteScene(pretty, scene);  // indented
  std::istringstream in(pretty.str());
  const Scene again = ReadScene(in, catalogue, "scene.json");
  EXPECT_EQ(SceneDigest(again), SceneDigest(scene));
  EXPECT_EQ(SceneDigest(scene).size(), 64u);
  scene.objects[0].position.x() += 1e-6;
  EXPECT_NE(SceneDigest(again), SceneDigest(scene));
}

}  // namespace
}  // namespace bodyspace::io
