#include "learn/space_empty_area.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <random>

#include "io/error.h"
#include "learn/space_figures.h"
#include "learn/space_shared.h"
#include "space_test_maps.h"

namespace bodyspace::learn {
namespace {

using ::testing::HasSubstr;

TEST(SharedWorkspaceTest, IsTheBandBothArmsReach) {
  const SpaceMap& tx = testing::TxMap();
  const SpaceMap& rx = testing::RxMap();
  const SharedWorkspace tx_in_rx = FindSharedWorkspace(tx, rx);
  const SharedWorkspace rx_in_tx = FindSharedWorkspace(rx, tx);
  ASSERT_FALSE(tx_in_rx.empty());
  ASSERT_FALSE(rx_in_tx.empty());
  // cell.md: the shared band is roughly y 0.03..0.24 m; the automatic radius is one edge.
  EXPECT_GT(tx_in_rx.cover_radius, 0.02);
  EXPECT_LT(tx_in_rx.cover_radius, 0.06);
  for (int i : tx_in_rx.neurons) {
    EXPECT_GT(tx.weights()(i, 1), 0.03 - 0.01);
    EXPECT_LT(tx.weights()(i, 1), 0.24 + tx_in_rx.cover_radius);
  }
  // Most of the band is found, and the far sides are not.
  int tx_in_band = 0;
  for (int i = 0; i < tx.num_neurons(); ++i) tx_in_band += tx.weights()(i, 1) < 0.2 ? 1 : 0;
  EXPECT_GT(tx_in_rx.size(), 0.8 * tx_in_band);
  EXPECT_LT(tx_in_rx.size(), tx.num_neurons() / 2);
  // An explicit radius is used as given.
  SharedWorkspaceOptions o;
  o.cover_radius = 0.001;
  EXPECT_LT(FindSharedWorkspace(tx, rx, o).size(), tx_in_rx.size());
}

// A crowded shared band: fuses and stands scattered over it.
std::vector<ObjectFootprint> CrowdedBand(unsigned seed, int count) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> x(-0.15, 0.38), y(0.03, 0.24), kind(0.0, 1.0);
  std::vector<ObjectFootprint> objects;
  for (int k = 0; k < count; ++k) {
    // Fuse 14x51 (radius 7 mm) or a stand 150 x 50 (footprint radius 79 mm).
    objects.push_back({Eigen::Vector3d(x(rng), y(rng), 0.0), kind(rng) < 0.7 ? 0.007 : 0.079});
  }
  return objects;
}

TEST(EmptyAreaTest, KeepsTheClearanceAndStaysInTheSharedRegion) {
  const SpaceMap& tx = testing::TxMap();
  const SharedWorkspace shared = FindSharedWorkspace(tx, testing::RxMap());
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const std::vector<ObjectFootprint> objects = CrowdedBand(seed, 10);
    const EmptyAreaOptions o;
    const EmptyArea area = FindEmptyArea(tx, shared, objects, o);
    ASSERT_TRUE(area.found()) << area.BriefReport();
    EXPECT_TRUE(shared.Contains(area.neuron));
    for (const ObjectFootprint& obj : objects) {
      EXPECT_GE(FootprintGap(obj, area.position), o.clearance - 1e-12) << "seed " << seed;
    }
    EXPECT_EQ(area.position, tx.weight(area.neuron));
    EXPECT_GE(area.gap, o.clearance);
    EXPECT_LT(area.admissible, area.candidates);
    // It is the least active admissible neuron.
    const ActivityField field(o.activity);
    for (int i : shared.neurons) {
      bool admissible = true;
      double near = 0.0;
      for (const ObjectFootprint& obj : objects) {
        admissible = admissible && FootprintGap(obj, tx.weight(i)) >= o.clearance;
        const double d = field.Distance(tx.weight(i), obj.centre);
        if (d <= o.gripper_width) near += field.Kernel(d);
      }
      if (admissible) {
        EXPECT_GE(near, area.activity) << "neuron " << i;
      }
    }
  }
}

TEST(EmptyAreaTest, PrefersAPlaceAwayFromTheClutter) {
  const SpaceMap& tx = testing::TxMap();
  const SharedWorkspace shared = FindSharedWorkspace(tx, testing::RxMap());
  // Objects on the left half of the band: the place goes to the right half.
  std::vector<ObjectFootprint> objects;
  for (double x = -0.15; x <= 0.1; x += 0.05) {
    for (double y = 0.05; y <= 0.22; y += 0.05) objects.push_back({{x, y, 0.0}, 0.007});
  }
  const EmptyArea area = FindEmptyArea(tx, shared, objects);
  ASSERT_TRUE(area.found()) << area.BriefReport();
  EXPECT_GT(area.position.x(), 0.1 + EmptyAreaOptions().clearance);
  EXPECT_EQ(area.activity, 0.0);
}

TEST(EmptyAreaTest, NoPlaceInAFullBand) {
  const SpaceMap& tx = testing::TxMap();
  const SharedWorkspace shared = FindSharedWorkspace(tx, testing::RxMap());
  std::vector<ObjectFootprint> objects;
  for (double x = -0.2; x <= 0.45; x += 0.06) {
    for (double y = 0.0; y <= 0.3; y += 0.06) objects.push_back({{x, y, 0.0}, 0.007});
  }
  const EmptyArea area = FindEmptyArea(tx, shared, objects);
  EXPECT_EQ(area.status, EmptyAreaStatus::kNoCandidate);
  EXPECT_THAT(area.message, HasSubstr("keeps 41 mm"));
  EXPECT_EQ(FindEmptyArea(tx, std::vector<int>{}, objects).status, EmptyAreaStatus::kNoCandidate);
  EmptyAreaOptions bad;
  bad.clearance = -1;
  EXPECT_EQ(FindEmptyArea(tx, shared, objects, bad).status, EmptyAreaStatus::kInvalidOptions);
}

TEST(EmptyAreaTest, OccupiedNeuronsLieUnderTheFootprints) {
  const SpaceMap& tx = testing::TxMap();
  const std::vector<ObjectFootprint> objects = {{{0.1, 0.3, 0.0}, 0.079}};
  const std::vector<int> occupied = OccupiedNeurons(tx, objects, 0.01);
  EXPECT_FALSE(occupied.empty());
  for (int i = 0; i < tx.num_neurons(); ++i) {
    const bool inside = FootprintGap(objects[0], tx.weight(i)) <= 0.01;
    EXPECT_EQ(inside, std::find(occupied.begin(), occupied.end(), i) != occupied.end());
  }
}

TEST(EmptyAreaTest, FootprintsOfASceneUseTheCatalogue) {
  io::Scene scene;
  scene.objects.push_back({"f1", "fuse-14x51", Eigen::Vector3d(0.1, 0.2, 0.0), 0.0, {}, {}, {}});
  scene.objects.push_back({"s1", "stand-3x14", Eigen::Vector3d(0.3, 0.0, 0.0), 0.4, {}, {}, {}});
  const io::Catalogue catalogue = io::DefaultCatalogue();
  const std::vector<ObjectFootprint> f = FootprintsOf(scene, catalogue);
  ASSERT_EQ(f.size(), 2u);
  EXPECT_NEAR(f[0].radius, 0.007, 1e-9);
  EXPECT_NEAR(f[0].centre.z(), 0.0255, 1e-9);
  EXPECT_NEAR(f[1].radius, catalogue.Get("stand-3x14").FootprintRadius(), 1e-12);
  scene.objects.push_back({"x", "no-such-kind", Eigen::Vector3d::Zero(), 0.0, {}, {}, {}});
  EXPECT_THROW(FootprintsOf(scene, catalogue), Error);
}

TEST(SpaceFiguresTest, MapsAndOverlayArePng) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("space_figures_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const SpaceMap& tx = testing::TxMap();
  const SpaceMap& rx = testing::RxMap();
  SaveSpaceMapPng(tx, "TX", (dir / "tx.png").string());
  SaveSharedWorkspacePng(tx, "TX", rx, "RX", FindSharedWorkspace(tx, rx),
                         FindSharedWorkspace(rx, tx), (dir / "shared.png").string());
  SaveGrowthPng({{500, tx}, {1000, tx}}, tx, "TX", (dir / "growth.png").string());
  for (const char* f : {"tx.png", "shared.png", "growth.png"}) {
    EXPECT_GT(std::filesystem::file_size(dir / f), 1000u) << f;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace bodyspace::learn
