#include "learn/value_field.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Dense>
#include <filesystem>
#include <random>

#include "learn/space_figures.h"
#include "learn/space_objects.h"
#include "space_test_maps.h"

namespace bodyspace::learn {
namespace {

// A w x h lattice of neurons 40 mm apart with 4-neighbour connections.
SpaceMap Lattice(int w, int h) {
  Points3 p(w * h, 3);
  std::vector<SpaceEdge> edges;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const int i = y * w + x;
      p.row(i) << 0.04 * x, 0.04 * y, 0.05;
      if (x + 1 < w) edges.push_back({i, i + 1, 0});
      if (y + 1 < h) edges.push_back({i, i + w, 0});
    }
  }
  return SpaceMap(p, edges);
}

// The reference: a dense solve of the system with occupied rows as identity rows.
Eigen::VectorXd DenseSolve(const SpaceMap& map, const ValueFieldOptions& o,
                           const std::vector<char>& occupied, const Eigen::VectorXd& r) {
  const int n = map.num_neurons();
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) a(i, i) = o.screening;
  for (const SpaceEdge& e : map.edges()) {
    a(e.a, e.a) += 1.0;
    a(e.b, e.b) += 1.0;
    a(e.a, e.b) -= 1.0;
    a(e.b, e.a) -= 1.0;
  }
  Eigen::VectorXd b = r;
  for (int i = 0; i < n; ++i) {
    if (!occupied[i]) continue;
    a.row(i).setZero();
    a.col(i).setZero();
    a(i, i) = 1.0;
    b[i] = 0.0;
  }
  return a.ldlt().solve(b);
}

TEST(ValueFieldTest, SolveMatchesADenseSolveThroughOccupancyChanges) {
  const SpaceMap& map = testing::TxMap();
  ValueFieldOptions o;
  o.refactor_interval = 1000;  // exercise the row modifications, not re-factorisation
  ValueField field(map, o);
  const int n = map.num_neurons();
  std::mt19937_64 rng(3);
  Eigen::VectorXd r = Eigen::VectorXd::Zero(n);
  r[5] = 1.0;
  r[n / 2] = 0.5;
  std::vector<char> occupied(static_cast<size_t>(n), 0);
  for (int round = 0; round < 6; ++round) {
    // Occupy some neurons, free some of the earlier ones.
    for (int k = 0; k < 8; ++k) {
      const int i = static_cast<int>(rng() % static_cast<unsigned>(n));
      occupied[i] = !occupied[i];
      if (occupied[i]) {
        field.Occupy(i);
      } else {
        field.Release(i);
      }
    }
    const Eigen::VectorXd v = field.Solve(r);
    const Eigen::VectorXd ref = DenseSolve(map, o, occupied, r);
    EXPECT_LT((v - ref).cwiseAbs().maxCoeff(), 1e-10 * ref.cwiseAbs().maxCoeff())
        << "round " << round;
  }
  EXPECT_EQ(field.stats().factorisations, 1);
  EXPECT_GT(field.stats().row_updates, 0);
  // Back to no occupancy: the original solution.
  field.SetOccupied({});
  const Eigen::VectorXd v = field.Solve(r);
  const Eigen::VectorXd ref = DenseSolve(map, o, std::vector<char>(n, 0), r);
  EXPECT_LT((v - ref).cwiseAbs().maxCoeff(), 1e-10 * ref.cwiseAbs().maxCoeff());
}

TEST(ValueFieldTest, RefactorisesAfterManyUpdates) {
  const SpaceMap map = Lattice(10, 10);
  ValueFieldOptions o;
  o.refactor_interval = 4;
  ValueField field(map, o);
  field.SetOccupied({11, 12, 13, 14, 15, 16});
  Eigen::VectorXd r = Eigen::VectorXd::Zero(100);
  r[99] = 1.0;
  const Eigen::VectorXd v = field.Solve(r);
  std::vector<char> occupied(100, 0);
  for (int i = 11; i <= 16; ++i) occupied[i] = 1;
  EXPECT_LT((v - DenseSolve(map, o, occupied, r)).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(field.stats().factorisations, 2);
}

TEST(ValueFieldTest, PathAvoidsAnOccupiedNeuronAndEndsAtTheGoal) {
  // A wall across the lattice with one gap: the path must go through the gap.
  const int w = 9, h = 9;
  const SpaceMap map = Lattice(w, h);
  ValueField field(map);
  std::vector<int> wall;
  for (int x = 0; x < w; ++x) {
    if (x != 7) wall.push_back(4 * w + x);
  }
  field.SetOccupied(wall);
  const int start = 0 * w + 1, goal = 8 * w + 1;
  const ViaPointPath path = field.Climb(start, goal);
  ASSERT_TRUE(path.reached()) << path.message;
  EXPECT_EQ(path.neurons.front(), start);
  EXPECT_EQ(path.neurons.back(), goal);
  EXPECT_EQ(path.via_points.rows(), static_cast<Eigen::Index>(path.neurons.size()));
  EXPECT_EQ(Eigen::Vector3d(path.via_points.bottomRows(1).transpose()), map.weight(goal));
  for (size_t k = 0; k < path.neurons.size(); ++k) {
    EXPECT_FALSE(field.IsOccupied(path.neurons[k])) << "via neuron " << path.neurons[k];
    if (k > 0) {
      EXPECT_TRUE(map.Connected(path.neurons[k - 1], path.neurons[k]));
    }
  }
  EXPECT_TRUE(std::find(path.neurons.begin(), path.neurons.end(), 4 * w + 7) != path.neurons.end());
  // The shortest way through the gap is 6 across, 8 up and 6 back: 20 connections of 40 mm.
  // Climbing the field is not a shortest-path search, but it must not wander.
  EXPECT_GE(path.length, 20 * 0.04 - 1e-9);
  EXPECT_LE(path.length, 1.5 * 20 * 0.04);
}

TEST(ValueFieldTest, ClosedWallMakesTheGoalUnreachable) {
  const int w = 6;
  const SpaceMap map = Lattice(w, 6);
  ValueField field(map);
  std::vector<int> wall;
  for (int x = 0; x < w; ++x) wall.push_back(3 * w + x);
  field.SetOccupied(wall);
  const ViaPointPath path = field.Climb(0, 5 * w);
  EXPECT_EQ(path.status, PathStatus::kUnreachable);
  EXPECT_THAT(path.message, ::testing::HasSubstr("no path of free neurons"));
  EXPECT_EQ(field.Climb(0, 1000).status, PathStatus::kInvalidQuery);
}

TEST(ValueFieldTest, StartAndGoalMayBeOccupied) {
  // A part is picked up where it stands and put into a stand: both ends are occupied.
  const SpaceMap map = Lattice(6, 6);
  ValueField field(map);
  field.SetOccupied({0, 35, 14});
  const ViaPointPath path = field.Climb(0, 35);
  ASSERT_TRUE(path.reached()) << path.message;
  EXPECT_EQ(std::find(path.neurons.begin(), path.neurons.end(), 14), path.neurons.end());
  // The occupancy the caller set is unchanged.
  EXPECT_TRUE(field.IsOccupied(0));
  EXPECT_TRUE(field.IsOccupied(35));
  EXPECT_EQ(field.num_occupied(), 3);
}

TEST(ValueFieldTest, PathAcrossALearntMapAroundObjects) {
  const SpaceMap& map = testing::TxMap();
  ValueField field(map);
  const std::vector<ObjectFootprint> objects = {{{0.1, 0.25, 0.0}, 0.079},
                                                {{0.25, 0.15, 0.0}, 0.007}};
  const std::vector<int> occupied = OccupiedNeurons(map, objects, 0.02);
  ASSERT_FALSE(occupied.empty());
  field.SetOccupied(occupied);
  const Eigen::Vector3d from(-0.1, 0.25, 0.05), to(0.35, 0.25, 0.05);
  const ViaPointPath path = field.Climb(from, to);
  ASSERT_TRUE(path.reached()) << path.message;
  for (int i : path.neurons) {
    for (const ObjectFootprint& o : objects) EXPECT_GT(FootprintGap(o, map.weight(i)), 0.02);
  }
  EXPECT_EQ(path.neurons.back(), map.Nearest(to));
  // Around the stand, not wildly longer than the straight line.
  EXPECT_LT(path.length, 2.5 * (to - from).norm());
  const auto file = std::filesystem::temp_directory_path() /
                    ("value_field_" + std::to_string(::getpid()) + ".png");
  Eigen::VectorXd r = Eigen::VectorXd::Zero(map.num_neurons());
  r[path.neurons.back()] = 1.0;
  SaveValueFieldPng(field, field.Solve(r), &path, "value field", file.string());
  EXPECT_GT(std::filesystem::file_size(file), 1000u);
  std::filesystem::remove(file);
}

TEST(ValueFieldTest, InverseLengthWeightsAndOptions) {
  ValueFieldOptions o;
  o.weighting = EdgeWeighting::kInverseLength;
  ValueField field(Lattice(4, 4), o);
  EXPECT_TRUE(field.Climb(0, 15).reached());
  std::string error;
  o.screening = 0.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_THAT(error, ::testing::HasSubstr("screening = 0"));
  EdgeWeighting w;
  EXPECT_TRUE(ParseEdgeWeighting("inverse-length", &w));
  EXPECT_EQ(w, EdgeWeighting::kInverseLength);
}

}  // namespace
}  // namespace bodyspace::learn
