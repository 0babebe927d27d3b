#include "learn/gng.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>

#include "learn/gng_fritzke.h"
#include "learn/gng_grid.h"
#include "learn/gng_paper.h"
#include "learn/space_metrics.h"
#include "learn/space_synthetic.h"

namespace bodyspace::learn {
namespace {

Points3 UniformCube(int n, double side, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, side);
  Points3 p(n, 3);
  for (int i = 0; i < n; ++i) p.row(i) << u(rng), u(rng), u(rng);
  return p;
}

SpaceMap Train(const GngOptions& options, const Points3& points, int passes = 1) {
  std::unique_ptr<GngLearner> gng = GngLearner::Create(options);
  gng->Initialise(points);
  for (int pass = 0; pass < passes; ++pass) {
    for (Eigen::Index i = 0; i < points.rows(); ++i) gng->Present(points.row(i).transpose());
    gng->BreakSequence();
  }
  return gng->Snapshot();
}

TEST(GngGridTest, TwoNearestMatchesExhaustiveSearch) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-0.1, 0.6);
  std::vector<Eigen::Vector3d> positions;
  GngGrid grid;
  grid.Reset(Eigen::AlignedBox3d(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.5, 0.4, 0.1)), 0.04,
             1000);
  // Some stored points lie outside the grid's box: the outer cells must still find them.
  for (int i = 0; i < 300; ++i) {
    positions.emplace_back(u(rng), u(rng), 0.2 * u(rng));
    grid.Insert(i, grid.CellOf(positions.back()));
  }
  for (int q = 0; q < 2000; ++q) {
    const Eigen::Vector3d p(1.4 * u(rng) - 0.2, 1.4 * u(rng) - 0.2, 0.5 * u(rng) - 0.1);
    int first, second;
    double d1, d2;
    grid.TwoNearest(p, positions, &first, &d1, &second, &d2);
    std::vector<double> d(positions.size());
    for (size_t i = 0; i < positions.size(); ++i) d[i] = (positions[i] - p).squaredNorm();
    std::vector<double> sorted = d;
    std::sort(sorted.begin(), sorted.end());
    ASSERT_DOUBLE_EQ(d1, sorted[0]) << "query " << q;
    ASSERT_DOUBLE_EQ(d2, sorted[1]) << "query " << q;
    ASSERT_DOUBLE_EQ(d[first], sorted[0]);
    ASSERT_DOUBLE_EQ(d[second], sorted[1]);
  }
}

TEST(GngGridTest, OneStoredPointHasNoSecond) {
  GngGrid grid;
  grid.Reset(Eigen::AlignedBox3d(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones()), 0.1, 1000);
  std::vector<Eigen::Vector3d> positions = {Eigen::Vector3d(0.5, 0.5, 0.5)};
  grid.Insert(0, grid.CellOf(positions[0]));
  int first, second;
  double d1, d2;
  grid.TwoNearest(Eigen::Vector3d(3, 3, 3), positions, &first, &d1, &second, &d2);
  EXPECT_EQ(first, 0);
  EXPECT_EQ(second, -1);
  EXPECT_TRUE(std::isinf(d2));
}

TEST(GngOptionsTest, NamesTheBrokenField) {
  GngOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error));
  o.paper.vigilance = 1.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_THAT(error, ::testing::HasSubstr("paper.vigilance = 1"));
  o = GngOptions();
  o.paper.sigma_e = -0.03;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_THAT(error, ::testing::HasSubstr("paper.sigma_e"));
  o = GngOptions();
  o.strategy = GngStrategy::kFritzke;
  o.fritzke.lambda = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_THAT(error, ::testing::HasSubstr("fritzke.lambda = 0"));
}

TEST(GngOptionsTest, StrategyNamesRoundTrip) {
  GngStrategy s;
  ASSERT_TRUE(ParseGngStrategy("fritzke", &s));
  EXPECT_EQ(s, GngStrategy::kFritzke);
  ASSERT_TRUE(ParseGngStrategy(ToString(GngStrategy::kPaper), &s));
  EXPECT_EQ(s, GngStrategy::kPaper);
  EXPECT_FALSE(ParseGngStrategy("kohonen", &s));
  GngEdgeRule r;
  ASSERT_TRUE(ParseGngEdgeRule("successive-winners", &r));
  EXPECT_EQ(r, GngEdgeRule::kSuccessiveWinners);
}

TEST(PaperGngTest, LiteralNormalisedKernelWouldAlwaysGrow) {
  // The reason for reading sigma_e as a length (gng_paper.h): with the paper's normalised
  // kernel 1 - G never drops below 1 - 1/sqrt(2 pi) = 0.60 > v.
  const double literal_floor = 1.0 - 1.0 / std::sqrt(2.0 * M_PI);
  EXPECT_GT(literal_floor, PaperGngOptions().vigilance);
  // The peak-one kernel used instead: no mismatch for a perfect match, growth past 0.76 sigma.
  PaperGngOptions o;
  o.sigma_e = 0.03;
  PaperGng gng(o, 1);
  gng.Initialise(Points3::Zero(1, 3));
  EXPECT_DOUBLE_EQ(gng.sigma_e(), 0.03);
  EXPECT_DOUBLE_EQ(gng.Mismatch(0.0), 0.0);
  EXPECT_NEAR(gng.Mismatch(0.03 * std::sqrt(2.0 * std::log(4.0 / 3.0))), 0.25, 1e-12);
}

TEST(PaperGngTest, AutomaticKernelWidthFollowsTheBabbledVolume) {
  // Points filling a 0.2 m cube occupy 4 x 4 x 4 cubes of 5 cm.
  const Points3 cube = UniformCube(20000, 0.2 - 1e-9, 8);
  EXPECT_NEAR(OccupiedVolume(cube, 0.05), 0.008, 1e-12);
  PaperGng gng(PaperGngOptions(), 1);
  gng.Initialise(cube);
  EXPECT_NEAR(gng.sigma_e(), 0.084 * 0.2, 1e-9);
  EXPECT_NEAR(gng.ResolvedParameters()["occupied_volume_m3"].get<double>(), 0.008, 1e-12);
  // Twice the size, twice the width: the map keeps its number of neurons.
  Points3 big = 2.0 * cube;
  PaperGng wide(PaperGngOptions(), 1);
  wide.Initialise(big);
  EXPECT_NEAR(wide.sigma_e(), 2.0 * gng.sigma_e(), 1e-9);
}

TEST(PaperGngTest, GrowthOnACubeCoversIt) {
  const Points3 train = UniformCube(8000, 0.2, 1);
  const Points3 held_out = UniformCube(1000, 0.2, 2);
  GngOptions o;
  const SpaceMap map = Train(o, train, 3);
  const SpaceMapMetrics m = ComputeSpaceMapMetrics(map, held_out);
  // The automatic width sizes the map like the paper's (about 480 neurons), here in a cube of
  // 0.2 m: one connected map at ~20 mm spacing.
  EXPECT_GT(m.neurons, 300);
  EXPECT_LT(m.neurons, 700);
  EXPECT_EQ(m.components, 1);
  EXPECT_LT(m.coverage_p95, 0.025);
  EXPECT_LT(m.quantisation_error, 0.015);
  // Every corner of the cube is represented.
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d corner(0.2 * (c & 1), 0.2 * ((c >> 1) & 1), 0.2 * ((c >> 2) & 1));
    double d;
    map.Nearest(corner, &d);
    EXPECT_LT(d, 0.05) << "corner " << corner.transpose();
  }
}

TEST(PaperGngTest, SmallerKernelGrowsDenserMaps) {
  const Points3 train = UniformCube(5000, 0.2, 3);
  GngOptions coarse, fine;
  coarse.paper.sigma_e = 0.04;
  fine.paper.sigma_e = 0.02;
  EXPECT_LT(2 * Train(coarse, train).num_neurons(), Train(fine, train).num_neurons());
}

TEST(PaperGngTest, DeterministicForASeed) {
  SyntheticBabbleOptions babble;
  babble.num_points = 3000;
  const Points3 points = SyntheticBabble(babble);
  GngOptions a, b;
  a.seed = b.seed = 5;
  const SpaceMap ma = Train(a, points), mb = Train(b, points);
  ASSERT_EQ(ma.num_neurons(), mb.num_neurons());
  ASSERT_EQ(ma.num_edges(), mb.num_edges());
  EXPECT_EQ(ma.weights(), mb.weights());
  b.seed = 6;
  // Another seed may grow another number of neurons: Eigen compares equal sizes only (its
  // assertion caught this in the sanitizer build; without it the comparison reads past the end).
  const SpaceMap mc = Train(b, points);
  EXPECT_TRUE(mc.weights().rows() != ma.weights().rows() || mc.weights() != ma.weights());
}

TEST(PaperGngTest, SuccessiveWinnerEdgesFollowTheMovement) {
  SyntheticBabbleOptions babble;
  babble.num_points = 4000;
  const Points3 points = SyntheticBabble(babble);
  GngOptions o;
  o.paper.edge_rule = GngEdgeRule::kSuccessiveWinners;
  const SpaceMap map = Train(o, points);
  // No edge much longer than the largest step between successive samples (plus the two
  // neurons' distances to their signals).
  for (double length : map.EdgeLengths()) EXPECT_LT(length, 0.2);
  EXPECT_GT(map.num_edges(), map.num_neurons());
}

TEST(PaperGngTest, CountersAddUpAndEveryNeuronStaysConnected) {
  SyntheticBabbleOptions babble;
  babble.num_points = 6000;
  GngOptions o;
  o.paper.age_max = 5;  // aggressive pruning, so step (g) has work to do
  std::unique_ptr<GngLearner> gng = GngLearner::Create(o);
  const Points3 points = SyntheticBabble(babble);
  gng->Initialise(points);
  for (Eigen::Index i = 0; i < points.rows(); ++i) gng->Present(points.row(i).transpose());
  const GngCounters& c = gng->counters();
  EXPECT_EQ(c.signals, points.rows());
  EXPECT_GT(c.removed_edges, 0);
  EXPECT_EQ(gng->num_neurons(), 1 + c.insertions - c.removed_neurons);
  const SpaceMap map = gng->Snapshot();
  for (int i = 0; i < map.num_neurons(); ++i) EXPECT_GT(map.Degree(i), 0) << "neuron " << i;
}

TEST(GngGraphTest, AgeingPrunesOldEdgesAndReportsOrphans) {
  GngGraph g;
  const int hub = g.AddNode(Eigen::Vector3d(0, 0, 0));
  const int a = g.AddNode(Eigen::Vector3d(0.1, 0, 0));
  const int b = g.AddNode(Eigen::Vector3d(0, 0.1, 0));
  const int c = g.AddNode(Eigen::Vector3d(0, 0, 0.1));
  g.Connect(hub, a);
  const int keep = g.Connect(hub, b);
  g.Connect(hub, c);
  g.Connect(b, c);
  std::vector<int> orphans;
  for (int k = 0; k < 3; ++k) g.AgeEdges(hub, keep, 2, &orphans);
  // hub-a and hub-c passed age 2 and went; a has nothing left, c still has b.
  EXPECT_EQ(g.num_edges(), 2);
  EXPECT_EQ(orphans, std::vector<int>{a});
  EXPECT_EQ(g.FindEdge(hub, a), -1);
  EXPECT_EQ(g.edge(keep).age, 0);
  g.RemoveNode(a);
  EXPECT_EQ(g.num_nodes(), 3);
  // The freed slot is reused.
  EXPECT_EQ(g.AddNode(Eigen::Vector3d(1, 1, 1)), a);
  const SpaceMap map = g.ToSpaceMap();
  EXPECT_EQ(map.num_neurons(), 4);
  EXPECT_EQ(map.num_edges(), 2);
}

TEST(FritzkeGngTest, ReachesItsSizeAndCoversTheCube) {
  const Points3 train = UniformCube(20000, 0.2, 6);
  const Points3 held_out = UniformCube(1000, 0.2, 7);
  GngOptions o;
  o.strategy = GngStrategy::kFritzke;
  o.fritzke.max_neurons = 150;
  std::unique_ptr<GngLearner> gng = GngLearner::Create(o);
  EXPECT_EQ(gng->MinimumSignals(), static_cast<std::int64_t>(1.2 * 100 * 150));
  gng->Initialise(train);
  for (Eigen::Index i = 0; i < train.rows(); ++i) gng->Present(train.row(i).transpose());
  const SpaceMap map = gng->Snapshot();
  EXPECT_EQ(map.num_neurons(), 150);
  const SpaceMapMetrics m = ComputeSpaceMapMetrics(map, held_out);
  EXPECT_LT(m.quantisation_error, 0.03);
  EXPECT_LT(m.topographic_error, 0.15);
  EXPECT_EQ(m.components, 1);
}

TEST(FritzkeGngTest, LazyDecayEqualsExplicitDecay) {
  // After n signals without wins, an error e has decayed to e d^n: check against the lazily
  // stored value by driving a two-neuron network far from one of its neurons.
  GngOptions o;
  o.strategy = GngStrategy::kFritzke;
  o.fritzke.lambda = 1000000;  // no insertion
  FritzkeGng gng(o.fritzke, 1);
  Points3 init(2, 3);
  init << 0, 0, 0, 1, 0, 0;
  gng.Initialise(init);
  // First signal: unit 0 wins with squared error 0.01.
  gng.Present(Eigen::Vector3d(0.1, 0, 0));
  int winner = gng.graph().position(0).x() < 0.5 ? 0 : 1;
  const double e0 = gng.Error(winner);
  EXPECT_NEAR(e0, 0.01 * o.fritzke.decay, 1e-15);
  // 80000 signals on the other unit: the stored errors are renormalised on the way (their
  // scale passes 1e-150 after ~69,000 signals).
  const int n = 80000;
  for (int k = 0; k < n; ++k) gng.Present(gng.graph().position(1 - winner));
  const double expected = e0 * std::pow(o.fritzke.decay, n);
  ASSERT_GT(expected, 0.0);
  EXPECT_NEAR(gng.Error(winner) / expected, 1.0, 1e-9);
}

}  // namespace
}  // namespace bodyspace::learn
