#pragma once

#include <filesystem>
#include <string_view>

namespace bodyspace::io {

// Staging names: what a writer fills next to a final name before one rename makes it final
// (io/atomic_file.h's temporaries, io/manifest.h's artifact directories, hw/deploy.h's
// application folders). "<name>.<kind>.<writer>-<pid>-<n>", where <writer> names this host and
// PID namespace, so that a later writer can tell a crashed writer's leftovers from a live
// writer's work.

// A staging name next to `path`, unique to this process and call; `kind` is "tmp" or "partial".
std::filesystem::path StagingSibling(const std::filesystem::path& path, std::string_view kind);

// Removes the staging names next to `path` whose writer ran on this host and is gone (killed,
// crashed, out of power). A previous artifact that a killed replacement had moved aside
// ("<staging>.old", only where the file system cannot exchange names) is moved back to `path`
// when nothing is there. Staging names of live writers, of other hosts and of older bodyspace
// versions are left alone. Best effort: returns how many it removed or restored, never throws.
int RemoveStaleStaging(const std::filesystem::path& path);

// Puts `staged` at `path`, replacing what is there (a file or a directory), then removes the
// old one. Where the file system can exchange two names (renameat2 RENAME_EXCHANGE: Linux's
// local file systems) `path` names the old or the new one at every moment; elsewhere the old
// one is moved aside first, and RemoveStaleStaging puts it back if the writer dies between the
// two renames. Throws Error naming `path` when it cannot.
void ReplaceAtomically(const std::filesystem::path& staged, const std::filesystem::path& path);

// ReplaceAtomically's way where names cannot be exchanged (e.g. NFS): `path` to
// "<staged>.old", `staged` to `path`, then the old one removed.
void ReplaceByMovingAside(const std::filesystem::path& staged, const std::filesystem::path& path);

}  // namespace bodyspace::io
