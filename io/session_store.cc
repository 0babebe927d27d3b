#include <iostream>

#include "io/artifact_store.h"

// The process's session store: where the stages register what they write and resolve the ids
// and tags given as inputs (`--store`, $BODYSPACE_STORE).
namespace bodyspace::io {
namespace fs = std::filesystem;

namespace {

fs::path& SessionStoreStorage() {
  static fs::path p;
  return p;
}

}  // namespace

void SetSessionStore(const fs::path& root) { SessionStoreStorage() = root; }
const fs::path& SessionStore() { return SessionStoreStorage(); }

void RegisterInSessionStore(const fs::path& artifact_dir) {
  if (SessionStore().empty()) return;
  try {
    ArtifactStore store(SessionStore());
    const std::string id = store.Register(artifact_dir);
    std::cerr << "registered " << artifact_dir.string() << " as " << id.substr(0, 12) << " in "
              << SessionStore().string() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "warning: " << artifact_dir.string() << " is written but not registered ("
              << e.what() << "); run: bodyspace artifacts register " << artifact_dir.string()
              << "\n";
  }
}

std::string ResolveArtifactInput(const std::string& ref) {
  std::error_code ec;
  if (ref.empty() || fs::exists(ref, ec) || SessionStore().empty()) return ref;
  if (!fs::exists(SessionStore() / "registry.sqlite", ec)) return ref;
  const std::size_t slash = ref.find('/');
  const std::string head = ref.substr(0, slash);
  ArtifactStore store(SessionStore());
  if (!store.Find(head)) return ref;
  const fs::path dir = store.Checkout(head);
  return slash == std::string::npos ? dir.string() : (dir / ref.substr(slash + 1)).string();
}

}  // namespace bodyspace::io
