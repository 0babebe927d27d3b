#include "io/space_map_format.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "io/error.h"

namespace bodyspace::io {
namespace {

using ::testing::HasSubstr;

SpaceMapFiles SmallMap() {
  SpaceMapFiles map;
  map.nodes.resize(4, 3);
  map.nodes << 0.0, 0.1, 0.02,  //
      0.04, 0.1, 0.02,          //
      0.04, 0.14, 0.05,         //
      -0.123456789, 0.3, 0.141;
  map.edges = {{0, 1, 0}, {2, 1, 7}, {0, 2, 25}};
  return map;
}

std::string WriteEdges(const SpaceMapFiles& map) {
  std::ostringstream out;
  WriteSpaceMapEdges(out, static_cast<int>(map.nodes.rows()), map.edges);
  return out.str();
}

std::string ReadEdgesError(const std::string& text, int expected_nodes) {
  std::istringstream in(text);
  try {
    ReadSpaceMapEdges(in, "edges.mtx", expected_nodes);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

std::string ReadNodesError(const std::string& text) {
  std::istringstream in(text);
  try {
    ReadSpaceMapNodes(in, "nodes.csv");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(SpaceMapFormatTest, NodesRoundTripToNanometres) {
  const SpaceMapFiles map = SmallMap();
  std::ostringstream out;
  WriteSpaceMapNodes(out, map.nodes);
  std::istringstream in(out.str());
  const Points3 read = ReadSpaceMapNodes(in, "nodes.csv");
  ASSERT_EQ(read.rows(), 4);
  EXPECT_LT((read - map.nodes).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(SpaceMapFormatTest, EdgesRoundTripAsLowerTriangle) {
  const SpaceMapFiles map = SmallMap();
  const std::string text = WriteEdges(map);
  EXPECT_EQ(text.rfind("%%MatrixMarket matrix coordinate real symmetric\n", 0), 0u);
  std::istringstream in(text);
  const std::vector<SpaceMapEdge> read = ReadSpaceMapEdges(in, "edges.mtx", 4);
  ASSERT_EQ(read.size(), 3u);
  // Lower triangle (a > b), column-major: (2,1) (3,1) (3,2) in 1-based terms.
  EXPECT_EQ(read[0].a, 1);
  EXPECT_EQ(read[0].b, 0);
  EXPECT_EQ(read[0].age, 0);
  EXPECT_EQ(read[1].a, 2);
  EXPECT_EQ(read[1].b, 0);
  EXPECT_EQ(read[1].age, 25);
  EXPECT_EQ(read[2].a, 2);
  EXPECT_EQ(read[2].b, 1);
  EXPECT_EQ(read[2].age, 7);
}

TEST(SpaceMapFormatTest, ReadsEitherTriangleAndIntegerField) {
  const std::string text =
      "%%MatrixMarket matrix coordinate integer symmetric\n% from elsewhere\n3 3 2\n1 2 4\n3 2 "
      "1\n";
  std::istringstream in(text);
  const std::vector<SpaceMapEdge> read = ReadSpaceMapEdges(in, "edges.mtx", 3);
  ASSERT_EQ(read.size(), 2u);
  EXPECT_EQ(read[0].a, 0);
  EXPECT_EQ(read[0].b, 1);
  EXPECT_EQ(read[0].age, 4);
}

TEST(SpaceMapFormatTest, RejectsMalformedEdgeFiles) {
  const std::string banner = "%%MatrixMarket matrix coordinate real symmetric\n";
  EXPECT_THAT(ReadEdgesError("", 3), HasSubstr("empty file"));
  EXPECT_THAT(ReadEdgesError("%%MatrixMarket matrix array real general\n3 3\n", 3),
              HasSubstr("coordinate"));
  EXPECT_THAT(ReadEdgesError("%%MatrixMarket matrix coordinate real general\n3 3 0\n", 3),
              HasSubstr("symmetric"));
  EXPECT_THAT(ReadEdgesError(banner + "3 4 0\n", 3), HasSubstr("square"));
  EXPECT_THAT(ReadEdgesError(banner + "4 4 0\n", 3), HasSubstr("map has 3 neurons"));
  EXPECT_THAT(ReadEdgesError(banner + "3 3 2\n2 1 0\n", 3), HasSubstr("truncated"));
  EXPECT_THAT(ReadEdgesError(banner + "3 3 1\n2 1 0\n3 1 0\n", 3), HasSubstr("more entries"));
  EXPECT_THAT(ReadEdgesError(banner + "3 3 1\n4 1 0\n", 3), HasSubstr("outside 1..3"));
  EXPECT_THAT(ReadEdgesError(banner + "3 3 1\n0 1 0\n", 3), HasSubstr("outside 1..3"));
  EXPECT_THAT(ReadEdgesError(banner + "3 3 1\n2 2 0\n", 3), HasSubstr("diagonal"));
  EXPECT_THAT(ReadEdgesError(banner + "3 3 2\n2 1 0\n1 2 3\n", 3), HasSubstr("stored twice"));
  EXPECT_THAT(ReadEdgesError(banner + "3 3 1\n2 1 nan\n", 3), HasSubstr("not finite"));
  EXPECT_THAT(ReadEdgesError(banner + "3 3 1\n2 1 -1\n", 3), HasSubstr("non-negative"));
  EXPECT_THAT(ReadEdgesError(banner + "3 3 1\n2 1 1.5\n", 3), HasSubstr("whole number"));
  EXPECT_THAT(ReadEdgesError(banner + "3 3 1\n2 x 1\n", 3), HasSubstr("integers"));
  EXPECT_THAT(ReadEdgesError(banner + "3 3 1\n2 1\n", 3), HasSubstr("row column age"));
  // The line is named.
  EXPECT_THAT(ReadEdgesError(banner + "3 3 1\n2 2 0\n", 3), HasSubstr("edges.mtx:3"));
}

TEST(SpaceMapFormatTest, RejectsMalformedNodeFiles) {
  EXPECT_THAT(ReadNodesError(""), HasSubstr("empty file"));
  EXPECT_THAT(ReadNodesError("a,b,c\n1,2,3\n"), HasSubstr("header"));
  EXPECT_THAT(ReadNodesError("x,y,z\n"), HasSubstr("no neurons"));
  EXPECT_THAT(ReadNodesError("x,y,z\n0.1,0.2\n"), HasSubstr("expected 3 fields"));
  EXPECT_THAT(ReadNodesError("x,y,z\n0.1,0.2,0.3,0.4\n"), HasSubstr("expected 3 fields"));
  EXPECT_THAT(ReadNodesError("x,y,z\n0.1,nan,0.3\n"), HasSubstr("field y: not finite"));
  EXPECT_THAT(ReadNodesError("x,y,z\n0.1,0.2,abc\n"), HasSubstr("field z: not a number"));
  EXPECT_THAT(ReadNodesError("x,y,z\n0.1,0.2,0.3\n150,0.2,0.3\n"), HasSubstr("nodes.csv:3"));
  EXPECT_THAT(ReadNodesError("x,y,z\n0.1,0.2,0.3\n150,0.2,0.3\n"), HasSubstr("metres"));
}

TEST(SpaceMapFormatTest, WriterRefusesWhatTheReaderWouldReject) {
  SpaceMapFiles map = SmallMap();
  map.edges.push_back({1, 0, 3});  // the edge 0-1 twice
  std::ostringstream out;
  EXPECT_THROW(WriteSpaceMapEdges(out, 4, map.edges), Error);
  map.edges = {{0, 4, 0}};
  EXPECT_THROW(WriteSpaceMapEdges(out, 4, map.edges), Error);
  map.edges = {{2, 2, 0}};
  EXPECT_THROW(WriteSpaceMapEdges(out, 4, map.edges), Error);
}

class SpaceMapFilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("space_map_format_test_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

TEST_F(SpaceMapFilesTest, DirectoryRoundTrip) {
  const SpaceMapFiles map = SmallMap();
  WriteSpaceMapFiles(dir_, map);
  const SpaceMapFiles read = ReadSpaceMapFiles(dir_);
  EXPECT_EQ(read.nodes.rows(), 4);
  EXPECT_EQ(read.edges.size(), 3u);
}

TEST_F(SpaceMapFilesTest, NodeCountMismatchIsNamed) {
  SpaceMapFiles map = SmallMap();
  WriteSpaceMapFiles(dir_, map);
  // A nodes.csv of another map with three neurons.
  std::ofstream(dir_ / kSpaceMapNodesFile) << "x,y,z\n0,0,0\n1,0,0\n0,1,0\n";
  try {
    ReadSpaceMapFiles(dir_);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("map has 3 neurons"));
    EXPECT_THAT(e.what(), HasSubstr("edges.mtx"));
  }
}

TEST_F(SpaceMapFilesTest, MissingFileIsNamed) {
  try {
    ReadSpaceMapFiles(dir_);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("nodes.csv"));
  }
}

// A size line may announce up to n (n - 1) / 2 entries; the reader reserved that many before
// reading one, so a two-line file without an expected size asked for 10^15 bytes.
TEST(SpaceMapFormat, EdgeCountOnlyBoundsTheEntries) {
  const std::string text =
      "%%MatrixMarket matrix coordinate integer symmetric\n16777216 16777216 100000000000000\n"
      "2 1 0\n";
  EXPECT_THAT(ReadEdgesError(text, -1),
              HasSubstr("edges.mtx: truncated: the size line announces 100000000000000 entries, "
                        "found 1"));
}

}  // namespace
}  // namespace bodyspace::io
