#include "io/artifact_store.h"

#include <fcntl.h>
#include <sqlite3.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <map>
#include <set>

#include "io/artifact_registry.h"
#include "io/atomic_file.h"
#include "io/error.h"
#include "io/json_fields.h"
#include "io/sha256.h"

namespace bodyspace::io {
namespace fs = std::filesystem;
using nlohmann::json;
using registry::Statement;
using registry::Transaction;

namespace {

constexpr int kSchemaVersion = 1;
// Long enough for a concurrent training job's registration (a few ms of copying metadata);
// objects are written outside the transaction.
constexpr int kBusyTimeoutMs = 60000;

bool IsHex(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
  });
}

bool IsTagName(const std::string& s) {
  if (s.empty() || !std::isalnum(static_cast<unsigned char>(s[0]))) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '@' ||
           c == '+' || c == '-';
  });
}

void Fsync(const fs::path& p) {
  const int fd = ::open(p.c_str(), O_RDONLY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

}  // namespace

ArtifactStore::ArtifactStore(const fs::path& root) : root_(root), db_(std::make_unique<Db>()) {
  std::error_code ec;
  fs::create_directories(root_ / "objects", ec);
  if (ec) throw Error(root_.string() + ": cannot create the store: " + ec.message());
  db_->path = root_ / "registry.sqlite";
  if (sqlite3_open_v2(db_->path.c_str(), &db_->handle,
                      SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX,
                      nullptr) != SQLITE_OK) {
    throw Error(db_->path.string() + ": cannot open the registry: " +
                (db_->handle ? sqlite3_errmsg(db_->handle) : "out of memory"));
  }
  sqlite3_busy_timeout(db_->handle, kBusyTimeoutMs);
  db_->Exec("PRAGMA journal_mode=WAL");
  db_->Exec("PRAGMA foreign_keys=ON");
  db_->Exec("PRAGMA synchronous=FULL");
  Transaction t(db_->handle, db_->path);
  Statement version = db_->Prepare("PRAGMA user_version");
  version.Step();
  const std::int64_t v = version.Int(0);
  if (v == 0) {
    db_->Exec(R"sql(
      CREATE TABLE IF NOT EXISTS artifacts(
        id TEXT PRIMARY KEY, kind TEXT NOT NULL, created TEXT NOT NULL,
        registered TEXT NOT NULL, command_line TEXT NOT NULL, code_version TEXT NOT NULL,
        options TEXT NOT NULL, metrics TEXT NOT NULL, origin TEXT NOT NULL);
      CREATE TABLE IF NOT EXISTS files(
        artifact TEXT NOT NULL REFERENCES artifacts(id) ON DELETE CASCADE,
        name TEXT NOT NULL, sha256 TEXT NOT NULL, bytes INTEGER NOT NULL,
        PRIMARY KEY(artifact, name));
      CREATE TABLE IF NOT EXISTS inputs(
        artifact TEXT NOT NULL REFERENCES artifacts(id) ON DELETE CASCADE,
        position INTEGER NOT NULL, role TEXT NOT NULL, path TEXT NOT NULL,
        sha256 TEXT NOT NULL, PRIMARY KEY(artifact, position));
      CREATE TABLE IF NOT EXISTS tags(
        name TEXT PRIMARY KEY, artifact TEXT NOT NULL REFERENCES artifacts(id));
      CREATE INDEX IF NOT EXISTS files_by_sha ON files(sha256);
      CREATE INDEX IF NOT EXISTS inputs_by_sha ON inputs(sha256);
      PRAGMA user_version = 1;
    )sql");
  } else if (v != kSchemaVersion) {
    throw Error(db_->path.string() + ": registry schema " + std::to_string(v) +
                " is not the one this build knows (" + std::to_string(kSchemaVersion) + ")");
  }
  t.Commit(db_->path);
}

ArtifactStore::~ArtifactStore() = default;

fs::path ArtifactStore::DefaultRoot() {
  if (const char* env = std::getenv("BODYSPACE_STORE"); env != nullptr && *env != '\0') {
    return env;
  }
  return fs::path(".bodyspace") / "store";
}

fs::path ArtifactStore::ObjectPath(const std::string& sha256) const {
  return root_ / "objects" / sha256.substr(0, 2) / sha256;
}

void ArtifactStore::StoreObject(const fs::path& source, const std::string& sha256) const {
  const fs::path target = ObjectPath(sha256);
  std::error_code ec;
  if (fs::exists(target, ec) && fs::file_size(target, ec) == fs::file_size(source)) {
    // Fresh again: a concurrent gc spares objects younger than its grace period, so it cannot
    // take this one between here and our transaction.
    fs::last_write_time(target, fs::file_time_type::clock::now(), ec);
    return;
  }
  fs::create_directories(target.parent_path(), ec);
  const fs::path tmp = TemporarySibling(target);
  fs::copy_file(source, tmp, fs::copy_options::overwrite_existing, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw Error(root_.string() + ": cannot store " + source.string() + ": " + ec.message());
  }
  Fsync(tmp);
  fs::permissions(tmp, fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read, ec);
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw Error(root_.string() + ": cannot store " + source.string() + ": " + ec.message());
  }
  Fsync(target.parent_path());
}

std::string ArtifactStore::Register(const fs::path& artifact_dir) {
  const Manifest m = ReadAndVerifyArtifact(artifact_dir, "");
  const fs::path manifest_path = artifact_dir / kManifestFileName;
  const std::string id = Sha256OfFile(manifest_path);
  {
    Statement exists = db_->Prepare("SELECT 1 FROM artifacts WHERE id = ?");
    exists.Bind(1, id);
    if (exists.Step()) return id;
  }
  // The objects first: a row must never name a file that is not there yet.
  std::vector<StoredFile> files;
  for (const ManifestFile& f : m.files) {
    StoreObject(artifact_dir / f.name, f.sha256);
    files.push_back({f.name, f.sha256, f.bytes});
  }
  StoreObject(manifest_path, id);
  files.push_back({kManifestFileName, id, fs::file_size(manifest_path)});

  std::error_code ec;
  const fs::path origin = fs::absolute(artifact_dir, ec);
  Transaction t(db_->handle, db_->path);
  {
    Statement again = db_->Prepare("SELECT 1 FROM artifacts WHERE id = ?");
    again.Bind(1, id);
    if (again.Step()) return id;  // another process registered it meanwhile
  }
  db_->Prepare(
         "INSERT INTO artifacts(id, kind, created, registered, command_line, code_version, "
         "options, metrics, origin) VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?)")
      .Bind(1, id)
      .Bind(2, m.kind)
      .Bind(3, m.created)
      .Bind(4, UtcNowIso8601())
      .Bind(5, m.producer.command_line)
      .Bind(6, m.producer.code_version)
      .Bind(7, m.producer.options.dump())
      .Bind(8, m.metrics.dump())
      .Bind(9, origin.string())
      .Run();
  for (const StoredFile& f : files) {
    db_->Prepare("INSERT INTO files(artifact, name, sha256, bytes) VALUES(?, ?, ?, ?)")
        .Bind(1, id)
        .Bind(2, f.name)
        .Bind(3, f.sha256)
        .Bind(4, static_cast<std::int64_t>(f.bytes))
        .Run();
  }
  for (std::size_t i = 0; i < m.inputs.size(); ++i) {
    db_->Prepare("INSERT INTO inputs(artifact, position, role, path, sha256) VALUES(?, ?, ?, ?, ?)")
        .Bind(1, id)
        .Bind(2, static_cast<std::int64_t>(i))
        .Bind(3, m.inputs[i].role)
        .Bind(4, m.inputs[i].path)
        .Bind(5, m.inputs[i].sha256)
        .Run();
  }
  t.Commit(db_->path);
  return id;
}

StoredArtifact ArtifactStore::Load(const std::string& id) const {
  StoredArtifact a;
  Statement s = db_->Prepare(
      "SELECT id, kind, created, registered, command_line, code_version, options, metrics, "
      "origin FROM artifacts WHERE id = ?");
  s.Bind(1, id);
  if (!s.Step()) throw Error(root_.string() + ": no artifact " + id);
  a.id = s.Text(0);
  a.kind = s.Text(1);
  a.created = s.Text(2);
  a.registered = s.Text(3);
  a.command_line = s.Text(4);
  a.code_version = s.Text(5);
  a.options = ParseJson(s.Text(6), db_->path.string() + ": options of " + id);
  a.metrics = ParseJson(s.Text(7), db_->path.string() + ": metrics of " + id);
  a.origin = s.Text(8);
  Statement f =
      db_->Prepare("SELECT name, sha256, bytes FROM files WHERE artifact = ? ORDER BY name");
  f.Bind(1, id);
  while (f.Step()) a.files.push_back({f.Text(0), f.Text(1), static_cast<std::uint64_t>(f.Int(2))});
  Statement in =
      db_->Prepare("SELECT role, path, sha256 FROM inputs WHERE artifact = ? ORDER BY position");
  in.Bind(1, id);
  while (in.Step()) a.inputs.push_back({in.Text(0), in.Text(1), in.Text(2)});
  Statement t = db_->Prepare("SELECT name FROM tags WHERE artifact = ? ORDER BY name");
  t.Bind(1, id);
  while (t.Step()) a.tags.push_back(t.Text(0));
  return a;
}

std::optional<StoredArtifact> ArtifactStore::Find(const std::string& ref) const {
  if (ref.empty()) return std::nullopt;
  {
    Statement t = db_->Prepare("SELECT artifact FROM tags WHERE name = ?");
    t.Bind(1, ref);
    if (t.Step()) return Load(t.Text(0));
  }
  if (ref.size() < 4 || ref.size() > 64 || !IsHex(ref)) return std::nullopt;
  Statement s = db_->Prepare("SELECT id FROM artifacts WHERE substr(id, 1, ?) = ? LIMIT 2");
  s.Bind(1, static_cast<std::int64_t>(ref.size())).Bind(2, ref);
  if (!s.Step()) return std::nullopt;
  const std::string id = s.Text(0);
  if (s.Step()) {
    throw Error(root_.string() + ": id prefix " + ref + " is ambiguous (give more digits)");
  }
  return Load(id);
}

StoredArtifact ArtifactStore::Get(const std::string& ref) const {
  std::optional<StoredArtifact> a = Find(ref);
  if (!a) throw Error(root_.string() + ": no artifact or tag \"" + ref + "\"");
  return *a;
}

std::vector<StoredArtifact> ArtifactStore::List(const std::string& kind) const {
  std::vector<std::string> ids;
  Statement s =
      db_->Prepare(kind.empty() ? "SELECT id FROM artifacts ORDER BY created, registered, id"
                                : "SELECT id FROM artifacts WHERE kind = ? "
                                  "ORDER BY created, registered, id");
  if (!kind.empty()) s.Bind(1, kind);
  while (s.Step()) ids.push_back(s.Text(0));
  std::vector<StoredArtifact> out;
  for (const auto& id : ids) out.push_back(Load(id));
  return out;
}

void ArtifactStore::Tag(const std::string& ref, const std::string& name) {
  Require(IsTagName(name), "tag \"" + name + "\"",
          "use letters, digits and . _ @ + - (starting with a letter or digit)");
  const StoredArtifact a = Get(ref);
  Transaction t(db_->handle, db_->path);
  db_->Prepare(
         "INSERT INTO tags(name, artifact) VALUES(?, ?) "
         "ON CONFLICT(name) DO UPDATE SET artifact = excluded.artifact")
      .Bind(1, name)
      .Bind(2, a.id)
      .Run();
  t.Commit(db_->path);
}

void ArtifactStore::Untag(const std::string& name) {
  Transaction t(db_->handle, db_->path);
  Statement s = db_->Prepare("DELETE FROM tags WHERE name = ?");
  s.Bind(1, name).Run();
  if (sqlite3_changes(db_->handle) == 0) {
    throw Error(root_.string() + ": no tag \"" + name + "\"");
  }
  t.Commit(db_->path);
}

// An input is the artifact whose manifest has its hash (a directory input) or, for a file
// input, every artifact that contains that file.
std::vector<std::string> ArtifactStore::ParentsOf(const StoredInput& input) const {
  std::vector<std::string> ids;
  Statement s = db_->Prepare("SELECT id FROM artifacts WHERE id = ?");
  s.Bind(1, input.sha256);
  if (s.Step()) return {s.Text(0)};
  Statement f = db_->Prepare(
      "SELECT DISTINCT artifact FROM files WHERE sha256 = ? AND name != 'manifest.json' "
      "ORDER BY artifact");
  f.Bind(1, input.sha256);
  while (f.Step()) ids.push_back(f.Text(0));
  return ids;
}

LineageNode ArtifactStore::Ancestors(const std::string& ref) const {
  std::function<LineageNode(const StoredArtifact&, const std::string&, std::set<std::string>)>
      build = [&](const StoredArtifact& a, const std::string& role, std::set<std::string> seen) {
        LineageNode node;
        node.role = role;
        node.artifact = a;
        seen.insert(a.id);
        for (const StoredInput& in : a.inputs) {
          const std::vector<std::string> parents = ParentsOf(in);
          if (parents.empty()) {
            LineageNode leaf;
            leaf.role = in.role;
            leaf.path = in.path;
            leaf.sha256 = in.sha256;
            node.children.push_back(leaf);
          }
          for (const std::string& p : parents) {
            if (seen.count(p)) continue;  // a content cycle cannot happen; stay safe anyway
            node.children.push_back(build(Load(p), in.role, seen));
          }
        }
        return node;
      };
  return build(Get(ref), "", {});
}

LineageNode ArtifactStore::Descendants(const std::string& ref) const {
  std::function<LineageNode(const StoredArtifact&, const std::string&, std::set<std::string>)>
      build = [&](const StoredArtifact& a, const std::string& role, std::set<std::string> seen) {
        LineageNode node;
        node.role = role;
        node.artifact = a;
        seen.insert(a.id);
        // Consumers name either this manifest or one of its files.
        Statement s = db_->Prepare(
            "SELECT DISTINCT i.artifact, i.role FROM inputs i WHERE i.sha256 = ?1 OR i.sha256 IN "
            "(SELECT sha256 FROM files WHERE artifact = ?1 AND name != 'manifest.json') "
            "ORDER BY i.artifact");
        s.Bind(1, a.id);
        std::vector<std::pair<std::string, std::string>> children;
        while (s.Step()) children.emplace_back(s.Text(0), s.Text(1));
        for (const auto& [id, r] : children) {
          if (seen.count(id)) continue;
          node.children.push_back(build(Load(id), r, seen));
        }
        return node;
      };
  return build(Get(ref), "", {});
}

VerifyReport ArtifactStore::Verify() const {
  VerifyReport report;
  std::map<std::string, std::vector<std::pair<std::string, std::string>>> users;
  {
    Statement s = db_->Prepare("SELECT sha256, artifact, name FROM files ORDER BY sha256");
    while (s.Step()) users[s.Text(0)].emplace_back(s.Text(1), s.Text(2));
    Statement n = db_->Prepare("SELECT count(*) FROM artifacts");
    n.Step();
    report.artifacts = static_cast<int>(n.Int(0));
  }
  for (const auto& [sha, names] : users) {
    ++report.objects;
    const fs::path p = ObjectPath(sha);
    std::error_code ec;
    std::string what;
    if (!fs::exists(p, ec)) {
      what = "missing";
    } else {
      report.bytes += fs::file_size(p, ec);
      const std::string actual = Sha256OfFile(p);
      if (actual != sha) what = "corrupted (its content hashes to " + actual.substr(0, 12) + ")";
    }
    if (what.empty()) continue;
    for (const auto& [artifact, name] : names) report.problems.push_back({artifact, name, what});
  }
  return report;
}

GcReport ArtifactStore::Gc(bool dry_run, std::chrono::seconds grace) {
  GcReport report;
  // Keep the tagged artifacts and everything they were made from.
  std::set<std::string> keep;
  {
    std::vector<std::string> tagged;
    Statement t = db_->Prepare("SELECT DISTINCT artifact FROM tags");
    while (t.Step()) tagged.push_back(t.Text(0));
    std::function<void(const LineageNode&)> mark = [&](const LineageNode& n) {
      if (n.artifact) keep.insert(n.artifact->id);
      for (const auto& c : n.children) mark(c);
    };
    for (const auto& id : tagged) mark(Ancestors(id));
  }
  {
    Statement s = db_->Prepare("SELECT id FROM artifacts ORDER BY id");
    while (s.Step()) {
      if (!keep.count(s.Text(0))) report.removed_artifacts.push_back(s.Text(0));
    }
  }
  if (!dry_run && !report.removed_artifacts.empty()) {
    Transaction t(db_->handle, db_->path);
    for (const auto& id : report.removed_artifacts) {
      db_->Prepare("DELETE FROM artifacts WHERE id = ?").Bind(1, id).Run();
    }
    t.Commit(db_->path);
  }
  // Objects no remaining row names (including leftovers of writers killed before their
  // transaction). Rows went first, so a crash here only leaves more garbage for next time.
  std::set<std::string> named;
  {
    Statement s = db_->Prepare("SELECT DISTINCT sha256 FROM files");
    while (s.Step()) named.insert(s.Text(0));
  }
  std::set<std::string> removed(report.removed_artifacts.begin(), report.removed_artifacts.end());
  if (dry_run) {
    Statement s = db_->Prepare("SELECT artifact, sha256 FROM files");
    std::set<std::string> kept_names;
    while (s.Step()) {
      if (!removed.count(s.Text(0))) kept_names.insert(s.Text(1));
    }
    named = kept_names;
  }
  std::error_code ec;
  for (const auto& bucket : fs::directory_iterator(root_ / "objects", ec)) {
    if (!bucket.is_directory()) continue;
    for (const auto& e : fs::directory_iterator(bucket.path(), ec)) {
      const std::string name = e.path().filename().string();
      if (named.count(name)) continue;
      // A writer stores objects before the transaction that names them: spare young ones.
      const auto written = fs::last_write_time(e.path(), ec);
      if (!ec && fs::file_time_type::clock::now() - written < grace) continue;
      ++report.removed_objects;
      report.freed_bytes += e.is_regular_file() ? e.file_size() : 0;
      if (!dry_run) fs::remove(e.path(), ec);
    }
  }
  if (!dry_run) {
    for (const auto& id : report.removed_artifacts) fs::remove_all(root_ / "checkout" / id, ec);
  }
  return report;
}

}  // namespace bodyspace::io
