#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <memory>
#include <vector>

#include "io/isa_world.h"
#include "perception/pcl_baseline.h"

namespace bodyspace::perception {
namespace {

TEST(PclFirewall, TheBaselineLibraryAllocatesLikePcl) {
  const io::IsaWorld w = baseline::World();
  EXPECT_EQ(w.vector_bits, 128);
  EXPECT_LE(w.eigen_max_align_bytes, 16);
  EXPECT_EQ(w.eigen_malloc_already_aligned, 1);
  EXPECT_EQ(io::IsaFirewallProblem(w, baseline::kInterfaceBytes), "");
  EXPECT_NO_THROW(CheckPclFirewall());
}

// Points go in allocated here, come back allocated there (a vector and a vector of vectors),
// and are freed here; the model is made there and destroyed from here.
TEST(PclFirewall, BuffersCrossBothWays) {
  std::vector<baseline::Xyz> grid;
  for (int i = 0; i < 20; ++i) {
    for (int j = 0; j < 20; ++j) {
      grid.push_back({0.001f * static_cast<float>(i), 0.001f * static_cast<float>(j), 0.0f});
      grid.push_back({0.5f + 0.001f * static_cast<float>(i), 0.001f * static_cast<float>(j), 0.0f});
    }
  }
  const std::vector<std::vector<int>> clusters =
      baseline::EuclideanClusters(grid, 0.003, 5, 100000);
  ASSERT_EQ(clusters.size(), 2u);
  EXPECT_EQ(clusters[0].size(), 400u);
  EXPECT_EQ(clusters[1].size(), 400u);

  Eigen::Matrix4f t = Eigen::Matrix4f::Identity();
  t(0, 3) = 1.0f, t(2, 3) = -2.0f;
  const std::vector<baseline::Xyz> moved = baseline::TransformPoints(grid, t.data());
  ASSERT_EQ(moved.size(), grid.size());
  EXPECT_FLOAT_EQ(moved[5].x, grid[5].x + 1.0f);
  EXPECT_FLOAT_EQ(moved[5].z, -2.0f);

  std::shared_ptr<baseline::IcpModel> model = baseline::MakeIcpModel(grid, 0.002f, 0.01f);
  float d2 = -1.0f;
  const int k = baseline::NearestModelPoint(*model, {0.0101f, 0.0051f, 0.0f}, &d2);
  ASSERT_GE(k, 0);
  EXPECT_NEAR(grid[static_cast<std::size_t>(k)].x, 0.010f, 1e-6);
  EXPECT_NEAR(grid[static_cast<std::size_t>(k)].y, 0.005f, 1e-6);
  EXPECT_LT(d2, 1e-6f);
  EXPECT_EQ(baseline::NearestModelPoint(*model, {5.0f, 5.0f, 5.0f}, &d2), -1);
  model.reset();
}

}  // namespace
}  // namespace bodyspace::perception
