#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <istream>
#include <ostream>
#include <string>

#include "io/manifest.h"

namespace bodyspace::io {

// A learnt reward field (what acting at each neuron of one arm's space map earns) on disk is an
// artifact directory of kind "reward-field" with
//   rewards.csv    header "reward", then one row per neuron of the space map it was learnt on,
//                  in that map's neuron order (the rows of its nodes.csv): the neuron's reward,
//                  dimensionless, >= 0; the field sums to 1;
//   manifest.json  with metrics["format"] = kRewardFieldFormat, metrics["neurons"] (the row
//                  count) and metrics["space_map_manifest_sha256"], the SHA-256 of that space
//                  map artifact's manifest.json (ArtifactManifestSha256): a map retrained since
//                  has another manifest, and a field learnt on it would reward the wrong places.
inline constexpr const char* kRewardFieldFormat = "bodyspace.reward-field/1";
inline constexpr const char* kRewardFieldKind = "reward-field";
inline constexpr const char* kRewardFieldFile = "rewards.csv";

// rewards.csv. Numbers are written with max_digits10 significant digits, so a save and load is
// bit-exact. The reader checks the header, one field per row, numbers that are finite and
// non-negative, at least one row and a positive sum; errors name `source` and the line. It does
// not ask for a sum of exactly 1: the learner's normalisation leaves rounding in the last bits.
// The writer refuses what the reader would reject.
void WriteRewardValues(std::ostream& out, const Eigen::VectorXd& rewards);
Eigen::VectorXd ReadRewardValues(std::istream& in, const std::string& source);

// rewards.csv into `dir` (atomically), e.g. an ArtifactWriter's staging directory. A field the
// reader would reject is refused, so a bad field is never written.
void WriteRewardFieldFiles(const std::filesystem::path& dir, const Eigen::VectorXd& rewards);
// rewards.csv of `dir` without a manifest (tests, hand-made fields).
Eigen::VectorXd ReadRewardFieldFiles(const std::filesystem::path& dir);
// A committed artifact: verifies the manifest (kind, hashes, format tag), reads rewards.csv and
// checks metrics.neurons against its rows when recorded. `manifest` receives the manifest when
// not null (its metrics.space_map_manifest_sha256 says which map the field belongs to).
Eigen::VectorXd ReadRewardFieldArtifact(const std::filesystem::path& dir,
                                        Manifest* manifest = nullptr);

}  // namespace bodyspace::io
