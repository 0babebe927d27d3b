#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "io/manifest.h"

namespace bodyspace::io {

// A content-addressed store of artifacts: every file is kept once under its SHA-256
// in `objects/`, and an SQLite registry (`registry.sqlite`, WAL mode, every write one
// transaction) records the artifacts, their files, their inputs and tags.
//
// An artifact's id is the SHA-256 of its manifest.json. The manifest lists every file with its
// hash, and an input artifact by the hash of its manifest, so the id pins the whole content and
// the lineage edges follow from the manifests alone: registering in any order gives the same
// graph.
//
// Crash safety without a journal of our own: objects are written (temp file, fsync, rename)
// before the transaction that names them commits, and garbage collection deletes rows before
// the objects they named. A process killed at any moment leaves at worst an unreferenced
// object, never a row pointing at a missing file.

struct StoredFile {
  std::string name;  // relative to the artifact directory
  std::string sha256;
  std::uint64_t bytes = 0;
};

struct StoredInput {
  std::string role;
  std::string path;    // where the input was when the artifact was made
  std::string sha256;  // of the input file, or of the input artifact's manifest
};

struct StoredArtifact {
  std::string id;  // 64 hex digits
  std::string kind;
  std::string created;     // from the manifest (ISO 8601 UTC)
  std::string registered;  // when it entered the store
  std::string command_line;
  std::string code_version;
  nlohmann::json options = nlohmann::json::object();
  nlohmann::json metrics = nlohmann::json::object();
  std::string origin;  // the directory it was registered from
  std::vector<StoredFile> files;
  std::vector<StoredInput> inputs;
  std::vector<std::string> tags;

  std::string ShortId() const { return id.substr(0, 12); }
};

// One node of a lineage tree: an artifact and, below it, its inputs (ancestors) or its
// consumers (descendants). Inputs that are plain files (a cell file, a scene) and not part of
// any stored artifact appear with `artifact` empty.
struct LineageNode {
  std::string role;  // the input role linking this node to its parent in the tree
  std::optional<StoredArtifact> artifact;
  std::string path;    // for a plain-file input
  std::string sha256;  // for a plain-file input
  std::vector<LineageNode> children;
};

struct StoreProblem {
  std::string artifact;  // id
  std::string file;
  std::string what;  // "missing" or "corrupted (sha256 ...)"
};

struct VerifyReport {
  int artifacts = 0;
  int objects = 0;
  std::uint64_t bytes = 0;
  std::vector<StoreProblem> problems;
  bool Ok() const { return problems.empty(); }
};

struct ImportReport {
  int artifacts = 0;                  // in the other store
  std::vector<std::string> imported;  // ids that were not here before
  int objects = 0;                    // files copied in (the others were here already)
  std::uint64_t bytes = 0;
  std::vector<std::string> tags_added;
  // Tags the other store gives another artifact than this one does: this store's are kept.
  std::vector<std::string> tags_kept;
};

struct GcReport {
  std::vector<std::string> removed_artifacts;  // ids
  int removed_objects = 0;
  std::uint64_t freed_bytes = 0;
};

class ArtifactStore {
 public:
  // Opens (creating if needed) the store rooted at `root`.
  explicit ArtifactStore(const std::filesystem::path& root);
  ~ArtifactStore();
  ArtifactStore(const ArtifactStore&) = delete;
  ArtifactStore& operator=(const ArtifactStore&) = delete;

  const std::filesystem::path& root() const { return root_; }

  // $BODYSPACE_STORE, else ./.bodyspace/store.
  static std::filesystem::path DefaultRoot();

  // Verifies the artifact directory (manifest and every file's hash), copies its files into
  // the store and records it. Registering the same artifact again is a no-op that returns the
  // same id. Throws Error naming the directory or the store.
  std::string Register(const std::filesystem::path& artifact_dir);

  // An artifact by full id, unique id prefix (at least 4 hex digits) or tag. nullopt when
  // nothing matches; Error when a prefix is ambiguous.
  std::optional<StoredArtifact> Find(const std::string& ref) const;
  // Like Find, but a missing artifact is an Error naming the store.
  StoredArtifact Get(const std::string& ref) const;
  // Every artifact (of `kind`, when not empty), oldest first.
  std::vector<StoredArtifact> List(const std::string& kind = "") const;

  // Names an artifact; an existing tag of that name moves to it. Names are
  // [A-Za-z0-9][A-Za-z0-9._@+-]* (e.g. "tx90l-body@v3").
  void Tag(const std::string& ref, const std::string& name);
  void Untag(const std::string& name);

  LineageNode Ancestors(const std::string& ref) const;
  LineageNode Descendants(const std::string& ref) const;

  // Re-hashes every stored object that a registered file names.
  VerifyReport Verify() const;

  // A directory holding the artifact's files as registered (hard links or copies of verified
  // objects): `checkout/<id>` inside the store, built atomically on first use. Throws when an
  // object is missing or does not match its hash.
  std::filesystem::path Checkout(const std::string& ref) const;

  // A self-contained copy: the artifact's files and manifest in `dir`, and every stored
  // ancestor in `dir/lineage/<kind>-<short id>/`, with `dir/lineage.json` naming the edges.
  void Export(const std::string& ref, const std::filesystem::path& dir) const;

  // Brings in every artifact of the store at `other` (a job's on another machine, say): its
  // objects first, each verified against its hash, then its rows (the artifact, its files, its
  // inputs, hence its lineage) and its tags in one transaction, as Register does. Artifacts
  // already here are skipped, so importing twice changes nothing; a tag this store already
  // gives another artifact stays as it is. Lineage edges follow from the manifests, so they
  // join up across stores. Throws Error naming the store and the problem (a missing or
  // corrupted object), before any row is written.
  ImportReport Import(const std::filesystem::path& other);

  // Removes every artifact that is neither tagged nor an ancestor of a tagged one, then every
  // object no remaining artifact names and not written within `grace` (a concurrent
  // registration writes its objects just before naming them). `dry_run` only reports.
  GcReport Gc(bool dry_run = false, std::chrono::seconds grace = std::chrono::minutes(10));

 private:
  struct Db;
  std::filesystem::path root_;
  std::unique_ptr<Db> db_;

  std::filesystem::path ObjectPath(const std::string& sha256) const;
  void StoreObject(const std::filesystem::path& source, const std::string& sha256) const;
  StoredArtifact Load(const std::string& id) const;
  std::vector<std::string> ParentsOf(const StoredInput& input) const;
  void CopyVerified(const StoredArtifact& a, const std::filesystem::path& dir) const;
};

// The store stages register their artifacts in (set by StageMain from --store or the
// environment; empty in library use and tests, where nothing registers unless asked).
void SetSessionStore(const std::filesystem::path& root);
const std::filesystem::path& SessionStore();

// Registers a committed artifact in the session store, if there is one. A failure is reported
// as a warning on stderr, not thrown: the artifact itself is already safely written, and
// `bodyspace artifacts register DIR` can record it later.
void RegisterInSessionStore(const std::filesystem::path& artifact_dir);

// A stage's input as the user named it: an existing path is returned as is; otherwise
// "REF" or "REF/sub/path", with REF an id, id prefix or tag in the session store, becomes the
// artifact's checkout (plus the sub-path). Anything else is returned unchanged, so the stage
// reports the missing file in its own words.
std::string ResolveArtifactInput(const std::string& ref);

}  // namespace bodyspace::io
