#include <map>
#include <set>
#include <system_error>

#include "io/artifact_registry.h"
#include "io/artifact_store.h"
#include "io/error.h"
#include "io/sha256.h"

// Importing another store: the way stores written by jobs on other machines come together.
namespace bodyspace::io {
namespace fs = std::filesystem;

ImportReport ArtifactStore::Import(const fs::path& other_root) {
  std::error_code ec;
  if (!fs::exists(other_root / "registry.sqlite", ec)) {
    throw Error(other_root.string() + ": not an artifact store (no registry.sqlite)");
  }
  if (fs::equivalent(other_root, root_, ec)) {
    throw Error(other_root.string() + ": is this store; nothing to import");
  }
  const ArtifactStore other(other_root);
  ImportReport report;
  const std::vector<StoredArtifact> all = other.List();
  report.artifacts = static_cast<int>(all.size());
  auto here = [&](const std::string& id) {
    registry::Statement s = db_->Prepare("SELECT 1 FROM artifacts WHERE id = ?");
    s.Bind(1, id);
    return s.Step();
  };
  // The objects first, each checked against the hash its rows name: a row must never name a
  // file that is not here, nor one that is not what the other store recorded.
  std::vector<const StoredArtifact*> fresh;
  std::set<std::string> copied;
  for (const StoredArtifact& a : all) {
    if (here(a.id)) continue;
    fresh.push_back(&a);
    for (const StoredFile& f : a.files) {
      if (copied.count(f.sha256)) continue;
      const fs::path source = other.ObjectPath(f.sha256);
      const std::string where =
          other_root.string() + ": artifact " + a.ShortId() + " file " + f.name;
      if (!fs::exists(source, ec)) throw Error(where + " is missing (run artifacts verify there)");
      if (Sha256OfFile(source) != f.sha256) {
        throw Error(where + " is corrupted (run artifacts verify there)");
      }
      const bool had = fs::exists(ObjectPath(f.sha256), ec);
      StoreObject(source, f.sha256);
      copied.insert(f.sha256);
      if (!had) {
        ++report.objects;
        report.bytes += fs::file_size(source, ec);
      }
    }
  }
  std::map<std::string, std::string> tags;  // name -> id in the other store
  for (const StoredArtifact& a : all) {
    for (const std::string& t : a.tags) tags[t] = a.id;
  }
  // Then every row in one transaction: a crash leaves the store as it was, plus objects.
  registry::Transaction t(db_->handle, db_->path);
  for (const StoredArtifact* a : fresh) {
    if (here(a->id)) continue;  // another process brought it in meanwhile
    db_->Prepare(
           "INSERT INTO artifacts(id, kind, created, registered, command_line, code_version, "
           "options, metrics, origin) VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?)")
        .Bind(1, a->id)
        .Bind(2, a->kind)
        .Bind(3, a->created)
        .Bind(4, a->registered)
        .Bind(5, a->command_line)
        .Bind(6, a->code_version)
        .Bind(7, a->options.dump())
        .Bind(8, a->metrics.dump())
        .Bind(9, a->origin)
        .Run();
    for (const StoredFile& f : a->files) {
      db_->Prepare("INSERT INTO files(artifact, name, sha256, bytes) VALUES(?, ?, ?, ?)")
          .Bind(1, a->id)
          .Bind(2, f.name)
          .Bind(3, f.sha256)
          .Bind(4, static_cast<std::int64_t>(f.bytes))
          .Run();
    }
    for (std::size_t i = 0; i < a->inputs.size(); ++i) {
      db_->Prepare(
             "INSERT INTO inputs(artifact, position, role, path, sha256) VALUES(?, ?, ?, ?, ?)")
          .Bind(1, a->id)
          .Bind(2, static_cast<std::int64_t>(i))
          .Bind(3, a->inputs[i].role)
          .Bind(4, a->inputs[i].path)
          .Bind(5, a->inputs[i].sha256)
          .Run();
    }
    report.imported.push_back(a->id);
  }
  for (const auto& [name, id] : tags) {
    registry::Statement s = db_->Prepare("SELECT artifact FROM tags WHERE name = ?");
    s.Bind(1, name);
    if (s.Step()) {
      if (s.Text(0) != id) report.tags_kept.push_back(name);
      continue;
    }
    db_->Prepare("INSERT INTO tags(name, artifact) VALUES(?, ?)").Bind(1, name).Bind(2, id).Run();
    report.tags_added.push_back(name);
  }
  t.Commit(db_->path);
  return report;
}

}  // namespace bodyspace::io
