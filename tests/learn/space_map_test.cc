#include "learn/space_map.h"

#include <cholmod.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <sstream>

#include "io/error.h"
#include "io/space_map_format.h"

namespace bodyspace::learn {
namespace {

using ::testing::HasSubstr;

// A 3 x 2 grid of neurons 40 mm apart, connected as a ladder.
SpaceMap Ladder() {
  Points3 w(6, 3);
  w << 0, 0, 0.05, 0.04, 0, 0.05, 0.08, 0, 0.05, 0, 0.04, 0.05, 0.04, 0.04, 0.05, 0.08, 0.04, 0.05;
  return SpaceMap(w, {{0, 1, 0}, {1, 2, 3}, {3, 4, 1}, {4, 5, 0}, {0, 3, 2}, {1, 4, 9}, {2, 5, 4}});
}

TEST(SpaceMapTest, AdjacencyAndGeometry) {
  const SpaceMap map = Ladder();
  EXPECT_EQ(map.num_neurons(), 6);
  EXPECT_EQ(map.num_edges(), 7);
  EXPECT_DOUBLE_EQ(map.MeanDegree(), 14.0 / 6.0);
  EXPECT_THAT(std::vector<int>(map.Neighbours(1).begin(), map.Neighbours(1).end()),
              ::testing::ElementsAre(0, 2, 4));
  EXPECT_TRUE(map.Connected(4, 1));
  EXPECT_FALSE(map.Connected(0, 4));
  for (double l : map.EdgeLengths()) EXPECT_NEAR(l, 0.04, 1e-12);
  int first, second;
  double d1, d2;
  map.TwoNearest(Eigen::Vector3d(0.041, 0.01, 0.05), &first, &second, &d1, &d2);
  EXPECT_EQ(first, 1);
  EXPECT_EQ(second, 4);
  int components = 0;
  map.ComponentLabels(&components);
  EXPECT_EQ(components, 1);
}

TEST(SpaceMapTest, RejectsBrokenContent) {
  Points3 w = Points3::Zero(2, 3);
  EXPECT_THROW(SpaceMap(Points3(0, 3), {}), Error);
  EXPECT_THROW(SpaceMap(w, {{0, 2, 0}}), Error);
  EXPECT_THROW(SpaceMap(w, {{1, 1, 0}}), Error);
  EXPECT_THROW(SpaceMap(w, {{0, 1, 0}, {1, 0, 0}}), Error);
  w(1, 2) = std::nan("");
  EXPECT_THROW(SpaceMap(w, {}), Error);
}

TEST(SpaceMapTest, FilesRoundTrip) {
  const SpaceMap map = Ladder();
  const io::SpaceMapFiles files = map.ToFiles();
  std::ostringstream nodes, edges;
  io::WriteSpaceMapNodes(nodes, files.nodes);
  io::WriteSpaceMapEdges(edges, map.num_neurons(), files.edges);
  std::istringstream nin(nodes.str()), ein(edges.str());
  io::SpaceMapFiles read;
  read.nodes = io::ReadSpaceMapNodes(nin, "nodes.csv");
  read.edges = io::ReadSpaceMapEdges(ein, "edges.mtx", static_cast<int>(read.nodes.rows()));
  const SpaceMap back = SpaceMap::FromFiles(read);
  EXPECT_LT((back.weights() - map.weights()).cwiseAbs().maxCoeff(), 1e-9);
  ASSERT_EQ(back.num_edges(), map.num_edges());
  for (const SpaceEdge& e : map.edges()) EXPECT_TRUE(back.Connected(e.a, e.b));
}

// The edge file is a Matrix Market file that SuiteSparse reads as it is: CHOLMOD's own reader
// gives the symmetric connection matrix with the ages as values.
TEST(SpaceMapTest, CholmodReadsTheEdgeFile) {
  const SpaceMap map = Ladder();
  std::ostringstream out;
  io::WriteSpaceMapEdges(out, map.num_neurons(), map.edges());
  std::string text = out.str();
  FILE* f = fmemopen(text.data(), text.size(), "r");
  ASSERT_NE(f, nullptr);
  cholmod_common c;
  cholmod_start(&c);
  c.print = 0;
  cholmod_sparse* a = cholmod_read_sparse(f, &c);
  std::fclose(f);
  ASSERT_NE(a, nullptr) << "CHOLMOD status " << c.status;
  EXPECT_EQ(a->nrow, 6u);
  EXPECT_EQ(a->ncol, 6u);
  EXPECT_NE(a->stype, 0);  // symmetric
  // Every stored entry is an edge of the map with its age (explicit zeros included).
  const auto* p = static_cast<const int*>(a->p);
  const auto* i = static_cast<const int*>(a->i);
  const auto* x = static_cast<const double*>(a->x);
  int entries = 0;
  for (int col = 0; col < 6; ++col) {
    for (int k = p[col]; k < p[col + 1]; ++k) {
      ++entries;
      const int row = i[k];
      ASSERT_TRUE(map.Connected(row, col)) << row << ", " << col;
      for (const SpaceEdge& e : map.edges()) {
        if ((e.a == row && e.b == col) || (e.a == col && e.b == row)) {
          EXPECT_EQ(x[k], e.age);
        }
      }
    }
  }
  EXPECT_EQ(entries, map.num_edges());
  cholmod_free_sparse(&a, &c);
  cholmod_finish(&c);
}

}  // namespace
}  // namespace bodyspace::learn
