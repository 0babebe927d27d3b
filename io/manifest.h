#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace bodyspace::io {

inline constexpr const char* kManifestFormat = "bodyspace.manifest/1";
inline constexpr const char* kManifestFileName = "manifest.json";

struct ManifestFile {
  std::string name;  // relative to the artifact directory
  std::uint64_t bytes = 0;
  std::string sha256;
};

struct ManifestInput {
  std::string role;  // e.g. "log", "cloud", "cell"
  std::string path;
  std::string sha256;  // of the file, or of the input artifact's manifest.json for a directory
};

struct Producer {
  std::string command_line;
  nlohmann::json options = nlohmann::json::object();
  std::string code_version;
};

// Every artifact is a directory with its files and this manifest.
struct Manifest {
  std::string kind;     // "babble", "body-model", "space-map", "frame", "plan", ...
  std::string created;  // ISO 8601 UTC
  Producer producer;
  std::vector<ManifestInput> inputs;
  std::vector<ManifestFile> files;
  nlohmann::json metrics = nlohmann::json::object();

  nlohmann::json ToJson() const;
  // `source` names the file in error messages.
  static Manifest FromJson(const nlohmann::json& j, const std::string& source);
};

// Current UTC time, ISO 8601 with seconds.
std::string UtcNowIso8601();
// The git version the binaries were built from.
std::string CodeVersion();

// Hash record of an input path (file or artifact directory).
ManifestInput DescribeInput(const std::string& role, const std::filesystem::path& path);
// The SHA-256 of DIR/manifest.json, the digest DescribeInput records for an artifact input: it
// names one version of the artifact (its files' hashes are in the manifest). Throws Error when
// `artifact_dir` is not an artifact directory.
std::string ArtifactManifestSha256(const std::filesystem::path& artifact_dir);

// Reads DIR/manifest.json, checks the format tag, that kind == expected_kind (when not empty),
// and that every listed file exists with the recorded size and SHA-256. Throws Error naming
// the artifact and the problem.
Manifest ReadAndVerifyArtifact(const std::filesystem::path& dir, const std::string& expected_kind);

// Builds an artifact in a staging directory next to its final place and renames it there on
// Commit(), so an interrupted stage never leaves half an artifact. Without Commit() the staging
// directory is removed. An existing destination is replaced only when `overwrite` is true.
class ArtifactWriter {
 public:
  ArtifactWriter(std::filesystem::path destination, std::string kind, bool overwrite);
  ~ArtifactWriter();
  ArtifactWriter(const ArtifactWriter&) = delete;
  ArtifactWriter& operator=(const ArtifactWriter&) = delete;

  // Where to write a file of the artifact (inside the staging directory).
  std::filesystem::path PathFor(const std::string& name) const;
  void AddInput(const std::string& role, const std::filesystem::path& path);
  Manifest& manifest() { return manifest_; }

  // Hashes every regular file in the staging directory, writes the manifest and moves the
  // directory into place. Returns the final directory.
  std::filesystem::path Commit();

 private:
  std::filesystem::path destination_;
  std::filesystem::path staging_;
  bool overwrite_;
  bool committed_ = false;
  Manifest manifest_;
};

}  // namespace bodyspace::io
