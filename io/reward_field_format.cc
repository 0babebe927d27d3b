#include "io/reward_field_format.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <iomanip>
#include <limits>
#include <sstream>
#include <utility>
#include <vector>

#include "io/atomic_file.h"
#include "io/csv_row.h"
#include "io/error.h"

namespace bodyspace::io {
namespace {

constexpr const char* kHeader = "reward";

// std::to_string's six decimals would print a reward of 1e-9 as 0.
std::string Number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// The checks the reader applies, for the writers to refuse a field they could not read back.
void CheckRewards(const Eigen::VectorXd& rewards, const std::string& where) {
  Require(rewards.size() >= 1, where, "refusing to write a reward field without neurons");
  for (Eigen::Index i = 0; i < rewards.size(); ++i) {
    const std::string neuron = "neuron " + std::to_string(i);
    Require(std::isfinite(rewards[i]), where, neuron + ": reward is NaN or infinite");
    Require(rewards[i] >= 0.0, where, neuron + ": negative reward " + Number(rewards[i]));
  }
  const double sum = rewards.sum();
  Require(sum > 0.0 && std::isfinite(sum), where,
          "the rewards sum to " + Number(sum) + ": a field must reward something");
}

}  // namespace

void WriteRewardValues(std::ostream& out, const Eigen::VectorXd& rewards) {
  CheckRewards(rewards, "WriteRewardValues");
  out << kHeader << '\n';
  // max_digits10: the shortest precision at which every double reads back to itself.
  out << std::setprecision(std::numeric_limits<double>::max_digits10);
  for (Eigen::Index i = 0; i < rewards.size(); ++i) out << rewards[i] << '\n';
}

Eigen::VectorXd ReadRewardValues(std::istream& in, const std::string& source) {
  std::string line;
  int line_no = 0;
  ReadCsvHeader(in, kHeader, source, "one row per neuron of the space map", &line_no);
  static constexpr std::array<const char*, 1> kColumns = {kHeader};
  std::vector<double> values;
  CsvNumbers row;
  while (std::getline(in, line)) {
    ++line_no;
    if (TrimField(line).empty()) continue;
    const std::string where = CsvWhere(source, line_no);
    ParseCsvNumbers(line, kColumns, where, &row);
    Require(row.values[0] >= 0.0, where,
            "reward " + std::string(row.fields[0]) + " is negative (rewards are >= 0)");
    values.push_back(row.values[0]);
  }
  Require(!values.empty(), source,
          "no neurons: the field needs one row per neuron of the space map after the header");
  const Eigen::VectorXd rewards =
      Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
  const double sum = rewards.sum();
  Require(sum > 0.0 && std::isfinite(sum), source,
          "the rewards sum to " + Number(sum) + ": a field must reward something");
  return rewards;
}

void WriteRewardFieldFiles(const std::filesystem::path& dir, const Eigen::VectorXd& rewards) {
  CheckRewards(rewards, dir.string());
  WriteFileAtomic(dir / kRewardFieldFile,
                  [&](std::ostream& out) { WriteRewardValues(out, rewards); });
}

Eigen::VectorXd ReadRewardFieldFiles(const std::filesystem::path& dir) {
  const std::filesystem::path path = dir / kRewardFieldFile;
  std::istringstream in(ReadFile(path));
  return ReadRewardValues(in, path.string());
}

Eigen::VectorXd ReadRewardFieldArtifact(const std::filesystem::path& dir, Manifest* manifest) {
  Manifest m = ReadAndVerifyArtifact(dir, kRewardFieldKind);
  const std::string where = (dir / kManifestFileName).string();
  Require(m.metrics.is_object() && m.metrics.contains("format") && m.metrics["format"].is_string(),
          where, "metrics.format: missing (expected \"" + std::string(kRewardFieldFormat) + "\")");
  const std::string format = m.metrics["format"].get<std::string>();
  Require(format == kRewardFieldFormat, where,
          "metrics.format: \"" + format + "\" is not \"" + kRewardFieldFormat + "\"");
  Eigen::VectorXd rewards = ReadRewardFieldFiles(dir);
  if (m.metrics.contains("neurons") && m.metrics["neurons"].is_number_integer()) {
    Require(m.metrics["neurons"].get<std::int64_t>() == rewards.size(), where,
            "metrics.neurons is " + std::to_string(m.metrics["neurons"].get<std::int64_t>()) +
                " but " + kRewardFieldFile + " has " + std::to_string(rewards.size()) + " rows");
  }
  if (manifest != nullptr) *manifest = std::move(m);
  return rewards;
}

}  // namespace bodyspace::io
