#include "io/reward_field_format.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "io/error.h"
#include "io/manifest.h"
#include "tests/io/test_dir.h"

namespace bodyspace::io {
namespace {

using ::testing::HasSubstr;

// Values whose shortest decimal forms need all 17 digits, and one subnormal: a writer with
// fewer digits (or fixed notation) loses bits.
Eigen::VectorXd SmallField() {
  Eigen::VectorXd r(5);
  r << 0.1, 1.0 / 3.0, 0.0, std::nextafter(0.2, 1.0), 4.9e-324;
  return r / r.sum();
}

std::string ReadError(const std::string& text) {
  std::istringstream in(text);
  try {
    ReadRewardValues(in, "rewards.csv");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(RewardFieldFormatTest, RoundTripIsBitExact) {
  const Eigen::VectorXd field = SmallField();
  std::ostringstream out;
  WriteRewardValues(out, field);
  EXPECT_EQ(out.str().rfind("reward\n", 0), 0u);
  std::istringstream in(out.str());
  const Eigen::VectorXd read = ReadRewardValues(in, "rewards.csv");
  ASSERT_EQ(read.size(), field.size());
  for (Eigen::Index i = 0; i < field.size(); ++i) EXPECT_EQ(read[i], field[i]) << "neuron " << i;
}

TEST(RewardFieldFormatTest, RejectsMalformedFilesNamingFileAndLine) {
  EXPECT_THAT(ReadError(""), HasSubstr("rewards.csv: empty file"));
  EXPECT_THAT(ReadError("value\n0.5\n"), HasSubstr("rewards.csv:1: expected the header"));
  EXPECT_THAT(ReadError("reward\n"), HasSubstr("rewards.csv: no neurons"));
  EXPECT_THAT(ReadError("reward\n0.5\nnan\n"), HasSubstr("rewards.csv:3"));
  EXPECT_THAT(ReadError("reward\n0.5\nnan\n"), HasSubstr("NaN or infinite"));
  EXPECT_THAT(ReadError("reward\ninf\n"), HasSubstr("NaN or infinite"));
  EXPECT_THAT(ReadError("reward\n0.5\n\n-0.25\n"), HasSubstr("rewards.csv:4"));
  EXPECT_THAT(ReadError("reward\n0.5\n\n-0.25\n"), HasSubstr("negative"));
  EXPECT_THAT(ReadError("reward\n0.5,0.5\n"), HasSubstr("rewards.csv:2: more than 1 columns"));
  EXPECT_THAT(ReadError("reward\nabc\n"), HasSubstr("rewards.csv:2: column reward"));
  EXPECT_THAT(ReadError("reward\n0\n0\n"), HasSubstr("rewards.csv: the rewards sum to 0"));
  // Blank lines and Windows line ends are not rows.
  std::istringstream in("reward\r\n\r\n0.25\r\n0.75\r\n");
  EXPECT_EQ(ReadRewardValues(in, "rewards.csv").size(), 2);
}

TEST(RewardFieldFormatTest, WriterRefusesWhatTheReaderWouldReject) {
  bodyspace::testing::TestDir dir;
  std::ostringstream out;
  EXPECT_THROW(WriteRewardValues(out, Eigen::VectorXd()), Error);
  for (const double bad :
       {-0.1, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    Eigen::VectorXd r = SmallField();
    r[1] = bad;
    EXPECT_THROW(WriteRewardValues(out, r), Error) << bad;
    EXPECT_THROW(WriteRewardFieldFiles(dir.path(), r), Error) << bad;
  }
  EXPECT_THROW(WriteRewardFieldFiles(dir.path(), Eigen::VectorXd::Zero(3)), Error);
  EXPECT_TRUE(out.str().empty());
  EXPECT_FALSE(std::filesystem::exists(dir.path() / kRewardFieldFile));
}

std::filesystem::path WriteArtifact(const bodyspace::testing::TestDir& dir,
                                    const Eigen::VectorXd& field, const nlohmann::json& metrics) {
  ArtifactWriter writer(dir.path() / "reward", kRewardFieldKind, true);
  WriteRewardFieldFiles(writer.PathFor(kRewardFieldFile).parent_path(), field);
  writer.manifest().metrics = metrics;
  return writer.Commit();
}

TEST(RewardFieldFormatTest, ArtifactRoundTripKeepsTheManifest) {
  bodyspace::testing::TestDir dir;
  const Eigen::VectorXd field = SmallField();
  const auto path = WriteArtifact(
      dir, field,
      {{"format", kRewardFieldFormat}, {"neurons", 5}, {"space_map_manifest_sha256", "ab"}});
  Manifest m;
  const Eigen::VectorXd read = ReadRewardFieldArtifact(path, &m);
  EXPECT_TRUE(read == field);
  EXPECT_EQ(m.kind, kRewardFieldKind);
  EXPECT_EQ(m.metrics["space_map_manifest_sha256"], "ab");
  EXPECT_EQ(ReadRewardFieldFiles(path), field);
}

TEST(RewardFieldFormatTest, ArtifactChecksFormatAndNeuronCount) {
  bodyspace::testing::TestDir dir;
  try {
    ReadRewardFieldArtifact(
        WriteArtifact(dir, SmallField(), {{"format", kRewardFieldFormat}, {"neurons", 6}}));
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("manifest.json: metrics.neurons is 6"));
    EXPECT_THAT(e.what(), HasSubstr("rewards.csv has 5 rows"));
  }
  EXPECT_THROW(ReadRewardFieldArtifact(
                   WriteArtifact(dir, SmallField(), {{"format", "bodyspace.space-map/1"}})),
               Error);
  EXPECT_THROW(ReadRewardFieldArtifact(WriteArtifact(dir, SmallField(), {{"neurons", 5}})), Error);
  // A modified rewards.csv no longer matches its manifest's hash.
  const auto path = WriteArtifact(dir, SmallField(), {{"format", kRewardFieldFormat}});
  std::ofstream(path / kRewardFieldFile, std::ios::app) << "0.5\n";
  EXPECT_THROW(ReadRewardFieldArtifact(path), Error);
}

TEST(RewardFieldFormatTest, ManifestDigestIsTheOneDescribeInputRecords) {
  bodyspace::testing::TestDir dir;
  const auto path = WriteArtifact(dir, SmallField(), {{"format", kRewardFieldFormat}});
  EXPECT_EQ(ArtifactManifestSha256(path), DescribeInput("reward", path).sha256);
  EXPECT_EQ(ArtifactManifestSha256(path).size(), 64u);
  EXPECT_THROW(ArtifactManifestSha256(path / kRewardFieldFile), Error);
  EXPECT_THROW(ArtifactManifestSha256(dir.path() / "nothing"), Error);
}

}  // namespace
}  // namespace bodyspace::io
