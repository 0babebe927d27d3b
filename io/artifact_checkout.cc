#include <unistd.h>

#include <functional>
#include <set>
#include <system_error>

#include "io/artifact_store.h"
#include "io/atomic_file.h"
#include "io/error.h"
#include "io/manifest.h"
#include "io/sha256.h"

// Copying stored artifacts out of the store: verified against their digests, into a checkout
// the store keeps or a directory the caller names.
namespace bodyspace::io {
namespace fs = std::filesystem;
using nlohmann::json;

void ArtifactStore::CopyVerified(const StoredArtifact& a, const fs::path& dir) const {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error(dir.string() + ": " + ec.message());
  for (const StoredFile& f : a.files) {
    const fs::path object = ObjectPath(f.sha256);
    const std::string where = root_.string() + ": artifact " + a.ShortId() + " file " + f.name;
    if (!fs::exists(object, ec)) {
      throw Error(where + " is missing from the store (run bodyspace artifacts verify)");
    }
    if (Sha256OfFile(object) != f.sha256) {
      throw Error(where + " is corrupted in the store (run bodyspace artifacts verify)");
    }
    const fs::path target = dir / f.name;
    fs::create_directories(target.parent_path(), ec);
    // A hard link costs nothing; objects are read-only, so the checkout cannot alter them.
    fs::create_hard_link(object, target, ec);
    if (ec) {
      ec.clear();
      fs::copy_file(object, target, fs::copy_options::overwrite_existing, ec);
      if (ec) throw Error(target.string() + ": " + ec.message());
    }
  }
}

fs::path ArtifactStore::Checkout(const std::string& ref) const {
  const StoredArtifact a = Get(ref);
  const fs::path dir = root_ / "checkout" / a.id;
  std::error_code ec;
  if (fs::exists(dir / kManifestFileName, ec)) {
    // Reused only if still intact: the reader verifies every file again anyway.
    try {
      ReadAndVerifyArtifact(dir, a.kind);
      return dir;
    } catch (const Error&) {
      fs::remove_all(dir, ec);
    }
  }
  fs::path staging = dir;
  staging += ".tmp." + std::to_string(::getpid());
  fs::remove_all(staging, ec);
  try {
    CopyVerified(a, staging);
  } catch (...) {
    fs::remove_all(staging, ec);
    throw;
  }
  fs::rename(staging, dir, ec);
  if (ec) {
    fs::remove_all(staging, ec);
    // Another process checked it out at the same moment: theirs is as good as ours.
    if (!fs::exists(dir / kManifestFileName)) {
      throw Error(dir.string() + ": cannot check out: " + ec.message());
    }
  }
  return dir;
}

void ArtifactStore::Export(const std::string& ref, const fs::path& dir) const {
  std::error_code ec;
  Require(!fs::exists(dir, ec), dir.string(), "exists already; export into a new directory");
  const LineageNode tree = Ancestors(ref);
  fs::path staging = dir;
  staging += ".tmp." + std::to_string(::getpid());
  fs::remove_all(staging, ec);
  try {
    CopyVerified(*tree.artifact, staging);
    json edges = json::array();
    std::set<std::string> copied;
    std::function<void(const LineageNode&)> walk = [&](const LineageNode& node) {
      for (const LineageNode& c : node.children) {
        if (!c.artifact) {
          edges.push_back({{"artifact", node.artifact->id},
                           {"role", c.role},
                           {"file", c.path},
                           {"sha256", c.sha256}});
          continue;
        }
        const std::string sub = c.artifact->kind + "-" + c.artifact->ShortId();
        edges.push_back({{"artifact", node.artifact->id},
                         {"role", c.role},
                         {"input", c.artifact->id},
                         {"directory", "lineage/" + sub}});
        if (copied.insert(c.artifact->id).second) {
          CopyVerified(*c.artifact, staging / "lineage" / sub);
        }
        walk(c);
      }
    };
    walk(tree);
    WriteFileAtomic(
        staging / "lineage.json",
        json{{"format", "bodyspace.lineage/1"}, {"artifact", tree.artifact->id}, {"edges", edges}}
                .dump(2) +
            "\n");
    fs::rename(staging, dir, ec);
    if (ec) throw Error(dir.string() + ": cannot export: " + ec.message());
  } catch (...) {
    fs::remove_all(staging, ec);
    throw;
  }
}

}  // namespace bodyspace::io
