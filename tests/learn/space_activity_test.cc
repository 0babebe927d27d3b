#include "learn/space_activity.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "space_test_maps.h"

namespace bodyspace::learn {
namespace {

TEST(ActivityFieldTest, GaussianKernelIsThePapers) {
  ActivityOptions o;
  o.sigma_s = 0.05;
  const ActivityField field(o);
  EXPECT_NEAR(field.Kernel(0.0), 1.0 / (std::sqrt(2.0 * M_PI) * 0.05), 1e-12);
  EXPECT_NEAR(field.Kernel(0.05) / field.Kernel(0.0), std::exp(-0.5), 1e-12);
}

TEST(ActivityFieldTest, ExponentialKernelIsTheOriginalCodes) {
  ActivityOptions o;
  o.kernel = ActivityKernel::kExponential;
  const ActivityField field(o);
  EXPECT_NEAR(field.Kernel(0.0), 5.64, 1e-12);
  EXPECT_NEAR(field.Kernel(0.1), 5.64 * std::exp(-1.0), 1e-12);
}

TEST(ActivityFieldTest, ActivityPeaksAtTheInput) {
  const SpaceMap& map = testing::TxMap();
  Points3 inputs(4, 3);
  inputs << 0.0, 0.2, 0.05, 0.3, 0.4, 0.1, -0.1, 0.1, 0.03, 0.2, 0.3, 0.08;
  for (ActivityKernel kernel : {ActivityKernel::kGaussian, ActivityKernel::kExponential}) {
    ActivityOptions o;
    o.kernel = kernel;
    const ActivityField field(o);
    const Eigen::MatrixXd x = field.PerInput(map, inputs);
    const std::vector<int> winners = field.Winners(map, inputs);
    for (int j = 0; j < inputs.rows(); ++j) {
      Eigen::Index most_active;
      x.col(j).maxCoeff(&most_active);
      EXPECT_EQ(most_active, map.Nearest(inputs.row(j).transpose())) << ToString(kernel);
      EXPECT_EQ(winners[j], most_active);
      // The winner sits at the input to within the map's quantisation.
      EXPECT_LT((map.weight(winners[j]) - inputs.row(j).transpose()).norm(), 0.04);
      // Activity falls with distance from the input.
      for (int i = 0; i < map.num_neurons(); ++i) {
        const double di = (map.weight(i) - inputs.row(j).transpose()).norm();
        const double dw = (map.weight(winners[j]) - inputs.row(j).transpose()).norm();
        if (di > dw + 1e-12) {
          EXPECT_LT(x(i, j), x(most_active, j));
        }
      }
    }
  }
}

TEST(ActivityFieldTest, SummedCountsOnlyInputsWithinTheRadius) {
  Points3 w(2, 3);
  w << 0, 0, 0, 1, 0, 0;
  const SpaceMap map(w, {{0, 1, 0}});
  Points3 inputs(2, 3);
  inputs << 0.01, 0, 0, 0.5, 0, 0;
  const ActivityField field;
  const Eigen::VectorXd all = field.Summed(map, inputs);
  const Eigen::VectorXd near = field.Summed(map, inputs, 0.1);
  EXPECT_NEAR(near[0], field.Kernel(0.01), 1e-12);
  EXPECT_EQ(near[1], 0.0);
  EXPECT_NEAR(all[0], field.Kernel(0.01) + field.Kernel(0.5), 1e-12);
}

TEST(ActivityFieldTest, PlanarDistanceIgnoresHeight) {
  ActivityOptions o;
  o.planar = true;
  const ActivityField field(o);
  EXPECT_EQ(field.Distance(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 0.3)), 0.0);
  std::string error;
  o.sigma_s = 0.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_THAT(error, ::testing::HasSubstr("sigma_s = 0"));
}

}  // namespace
}  // namespace bodyspace::learn
