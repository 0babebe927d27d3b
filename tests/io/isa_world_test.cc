#include "io/isa_world.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cstdint>
#include <numeric>
#include <vector>

#include "io/error.h"
#include "io/pcd_baseline.h"

namespace bodyspace::io {
namespace {
using ::testing::HasSubstr;

bool Aligned(const void* p, std::uintptr_t bytes) {
  return reinterpret_cast<std::uintptr_t>(p) % bytes == 0;
}

TEST(IsaFirewall, EachWorldRecordsWhatItWasCompiledFor) {
  const IsaWorld native = NativeWorld();
  EXPECT_EQ(native.eigen_max_align_bytes, EIGEN_MAX_ALIGN_BYTES);
  EXPECT_EQ(native.vector_bits, BODYSPACE_VECTOR_BITS);
  // Debian's PCL is baseline x86-64: its library must be too, whatever ours is.
  const IsaWorld pcd = baseline::World();
  EXPECT_EQ(pcd.vector_bits, 128);
  EXPECT_LE(pcd.eigen_max_align_bytes, 16);
  EXPECT_EQ(pcd.eigen_malloc_already_aligned, 1);
  EXPECT_EQ(pcd.interface_bytes, baseline::kInterfaceBytes);
}

TEST(IsaFirewall, HoldsInThisBuild) {
  EXPECT_EQ(IsaFirewallProblem(baseline::World(), baseline::kInterfaceBytes), "");
  EXPECT_NO_THROW(CheckIsaFirewall());
}

TEST(IsaFirewall, RefusesAWideBaselineOrAnotherInterface) {
  IsaWorld wide = baseline::World();
  wide.eigen_max_align_bytes = 64;
  wide.eigen_malloc_already_aligned = 0;
  wide.vector_bits = 512;
  EXPECT_THAT(IsaFirewallProblem(wide, baseline::kInterfaceBytes),
              HasSubstr("does not allocate like Debian's PCL"));
  const IsaWorld other = baseline::World();
  EXPECT_THAT(IsaFirewallProblem(other, baseline::kInterfaceBytes + 8),
              HasSubstr("bytes of interface PODs"));
}

TEST(IsaFirewall, BuffersAllocatedInTheBaselineWorldAreFreedInOurs) {
  for (std::size_t n : {0u, 1u, 3u, 17u, 1000u, 100000u}) {
    std::vector<float> v = baseline::AllocateRamp(n, 0.5f);
    ASSERT_EQ(v.size(), n);
    for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(v[i], 0.5f * static_cast<float>(i));
    // Grown and freed here: the allocator of both worlds is the same operator new.
    v.resize(2 * n + 1, 1.0f);
    const Eigen::Map<const Eigen::VectorXf> view(v.data(), static_cast<Eigen::Index>(v.size()));
    const Eigen::VectorXf copy = view;  // our Eigen's own (aligned) heap block
    EXPECT_TRUE(Aligned(copy.data(), EIGEN_MAX_ALIGN_BYTES > 0 ? EIGEN_MAX_ALIGN_BYTES : 1));
    for (std::size_t i = 0; i < v.size(); ++i) ASSERT_EQ(copy[static_cast<Eigen::Index>(i)], v[i]);
  }
}

TEST(IsaFirewall, BuffersAllocatedInOurWorldAreFreedInTheBaseline) {
  for (std::size_t n : {1u, 5u, 4096u, 250000u}) {
    std::vector<float> v(n);
    std::iota(v.begin(), v.end(), 0.0f);
    const double expected = 0.5 * static_cast<double>(n) * static_cast<double>(n - 1);
    EXPECT_DOUBLE_EQ(baseline::SumAndRelease(std::move(v)), expected);
  }
}

TEST(IsaFirewall, TheBaselineWorldWritesIntoOurEigenStorage) {
  Eigen::MatrixXf m(333, 3);
  ASSERT_TRUE(Aligned(m.data(), EIGEN_MAX_ALIGN_BYTES > 0 ? EIGEN_MAX_ALIGN_BYTES : 1));
  baseline::FillRamp(m.data(), static_cast<std::size_t>(m.size()), 2.0f);
  for (Eigen::Index i = 0; i < m.size(); ++i) ASSERT_EQ(m.data()[i], 2.0f * static_cast<float>(i));
  m.resize(1000, 3);  // freed and reallocated by our Eigen after the baseline wrote it
  baseline::FillRamp(m.data(), static_cast<std::size_t>(m.size()), 1.0f);
  EXPECT_EQ(m(999, 2), 2999.0f);
}

}  // namespace
}  // namespace bodyspace::io
