#include "io/manifest.h"

#include <algorithm>
#include <chrono>
#include <ctime>

#include "io/artifact_store.h"
#include "io/atomic_file.h"
#include "io/code_version.h"  // generated in the build tree
#include "io/error.h"
#include "io/json_fields.h"
#include "io/path_check.h"
#include "io/sha256.h"
#include "io/stage.h"
#include "io/staging.h"

namespace bodyspace::io {
namespace fs = std::filesystem;
using nlohmann::json;

json Manifest::ToJson() const {
  json j;
  j["format"] = kManifestFormat;
  j["kind"] = kind;
  j["created"] = created;
  j["producer"] = {{"command_line", producer.command_line},
                   {"options", producer.options},
                   {"code_version", producer.code_version}};
  j["inputs"] = json::array();
  for (const auto& in : inputs) {
    j["inputs"].push_back({{"role", in.role}, {"path", in.path}, {"sha256", in.sha256}});
  }
  j["files"] = json::array();
  for (const auto& f : files) {
    j["files"].push_back({{"name", f.name}, {"bytes", f.bytes}, {"sha256", f.sha256}});
  }
  j["metrics"] = metrics;
  return j;
}

namespace {
bool IsHex64(const std::string& s) {
  return s.size() == 64 && std::all_of(s.begin(), s.end(), [](char c) {
           return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
         });
}
}  // namespace

Manifest Manifest::FromJson(const json& j, const std::string& source) {
  JsonFields f(j, source);
  f.RequireFormat(kManifestFormat);
  Manifest m;
  m.kind = f.String("kind");
  m.created = f.String("created");
  const JsonFields p = f.Child("producer");
  m.producer.command_line = p.String("command_line");
  m.producer.code_version = p.String("code_version");
  if (p.Has("options")) m.producer.options = p.raw().at("options");
  for (const auto& in : f.Array("inputs")) {
    m.inputs.push_back({in.String("role"), in.String("path"), in.String("sha256")});
  }
  for (const auto& file : f.Array("files")) {
    ManifestFile mf;
    mf.name = file.String("name");
    if (mf.name.empty() || mf.name.find("..") != std::string::npos || mf.name[0] == '/') {
      file.Fail("name", "must be a relative path inside the artifact");
    }
    if (!file.Has("bytes")) file.Fail("bytes", "missing");
    const json& bytes = file.raw().at("bytes");
    if (!bytes.is_number_unsigned() &&
        !(bytes.is_number_integer() && bytes.get<long long>() >= 0)) {
      file.Fail("bytes", "expected a non-negative integer");
    }
    mf.bytes = bytes.get<std::uint64_t>();
    mf.sha256 = file.String("sha256");
    if (!IsHex64(mf.sha256)) file.Fail("sha256", "expected 64 lower-case hex digits");
    m.files.push_back(mf);
  }
  if (f.Has("metrics")) m.metrics = j.at("metrics");
  return m;
}

std::string UtcNowIso8601() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string CodeVersion() { return BODYSPACE_CODE_VERSION; }

ManifestInput DescribeInput(const std::string& role, const fs::path& path) {
  std::error_code ec;
  const fs::path abs = fs::absolute(path, ec);
  if (fs::is_directory(path, ec)) {
    const fs::path m = path / kManifestFileName;
    if (!fs::exists(m)) throw Error(path.string() + ": not an artifact (no manifest.json)");
    return {role, abs.string(), Sha256OfFile(m)};
  }
  if (!fs::exists(path, ec)) throw Error(path.string() + ": no such file");
  return {role, abs.string(), Sha256OfFile(path)};
}

std::string ArtifactManifestSha256(const fs::path& artifact_dir) {
  std::error_code ec;
  // DescribeInput hashes a plain file itself; only a directory has a manifest to hash.
  if (!fs::is_directory(artifact_dir, ec)) {
    throw Error(artifact_dir.string() +
                ": not an artifact directory (does not exist or is a file)");
  }
  return DescribeInput("artifact", artifact_dir).sha256;
}

Manifest ReadAndVerifyArtifact(const fs::path& dir, const std::string& expected_kind) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw Error(dir.string() + ": not an artifact directory (does not exist or is a file)");
  }
  const fs::path mpath = dir / kManifestFileName;
  if (!fs::exists(mpath)) throw Error(dir.string() + ": not an artifact (no manifest.json)");
  const Manifest m = Manifest::FromJson(ReadJsonFile(mpath.string()), mpath.string());
  if (!expected_kind.empty() && m.kind != expected_kind) {
    throw Error(mpath.string() + ": artifact kind is \"" + m.kind + "\", expected \"" +
                expected_kind + "\"");
  }
  for (const auto& f : m.files) {
    const fs::path p = dir / f.name;
    if (const std::string problem = PathProblem(p, PathKind::kFile); !problem.empty()) {
      throw Error(p.string() + ": listed in the manifest but " +
                  (problem == "does not exist" ? "missing" : problem));
    }
    const auto size = fs::file_size(p, ec);
    if (ec || size != f.bytes) {
      throw Error(p.string() + ": size " + std::to_string(size) + " bytes, manifest says " +
                  std::to_string(f.bytes) + " (truncated or modified)");
    }
    if (Sha256OfFile(p) != f.sha256) {
      throw Error(p.string() + ": SHA-256 does not match the manifest (corrupted or modified)");
    }
  }
  return m;
}

ArtifactWriter::ArtifactWriter(fs::path destination, std::string kind, bool overwrite)
    : destination_(std::move(destination)), overwrite_(overwrite) {
  if (destination_.empty()) throw Error("artifact: empty output path");
  if (destination_.filename().empty()) destination_ = destination_.parent_path();
  std::error_code ec;
  // Before the existence check: a replacement killed between its renames put the previous
  // artifact aside, and this brings it back.
  RemoveStaleStaging(destination_);
  if (fs::exists(destination_, ec) && !overwrite_) {
    throw Error(destination_.string() + ": already exists (pass --overwrite to replace it)");
  }
  const fs::path parent = destination_.parent_path();
  if (!parent.empty()) {
    fs::create_directories(parent, ec);
    if (ec) throw Error(parent.string() + ": cannot create directory: " + ec.message());
  }
  staging_ = StagingSibling(destination_, "partial");
  fs::create_directories(staging_, ec);
  if (ec) throw Error(staging_.string() + ": cannot create staging directory: " + ec.message());
  manifest_.kind = std::move(kind);
  manifest_.created = UtcNowIso8601();
  manifest_.producer.command_line = CurrentCommandLine();
  manifest_.producer.code_version = CodeVersion();
}

ArtifactWriter::~ArtifactWriter() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
}

fs::path ArtifactWriter::PathFor(const std::string& name) const { return staging_ / name; }

void ArtifactWriter::AddInput(const std::string& role, const fs::path& path) {
  manifest_.inputs.push_back(DescribeInput(role, path));
}

fs::path ArtifactWriter::Commit() {
  if (committed_) throw Error(destination_.string() + ": artifact committed twice");
  manifest_.files.clear();
  std::vector<fs::path> paths;
  for (const auto& e : fs::recursive_directory_iterator(staging_)) {
    if (!e.is_regular_file()) continue;
    const fs::path rel = fs::relative(e.path(), staging_);
    if (rel == kManifestFileName) continue;
    if (rel.filename().string().find(".tmp.") != std::string::npos) continue;
    paths.push_back(rel);
  }
  std::sort(paths.begin(), paths.end());
  for (const auto& rel : paths) {
    const fs::path p = staging_ / rel;
    manifest_.files.push_back({rel.generic_string(), fs::file_size(p), Sha256OfFile(p)});
  }
  WriteFileAtomic(staging_ / kManifestFileName, manifest_.ToJson().dump(2) + "\n");
  std::error_code ec;
  if (fs::exists(destination_, ec)) {
    if (!overwrite_) {
      throw Error(destination_.string() + ": appeared while writing (pass --overwrite)");
    }
    // The destination names the old or the new artifact at every moment, never half of each.
    ReplaceAtomically(staging_, destination_);
  } else {
    fs::rename(staging_, destination_, ec);
    if (ec) {
      throw Error(destination_.string() + ": cannot move the artifact into place: " + ec.message());
    }
  }
  committed_ = true;
  RegisterInSessionStore(destination_);
  return destination_;
}

}  // namespace bodyspace::io
