#pragma once

#include <filesystem>
#include <functional>
#include <ostream>
#include <string>
#include <string_view>

namespace bodyspace::io {

// Writes `content` to `path` through a temporary file in the same directory, fsync and rename,
// so a reader sees either the old file or the whole new one, never a part.
void WriteFileAtomic(const std::filesystem::path& path, std::string_view content);

// Same, but the content is produced by `write` into a stream.
void WriteFileAtomic(const std::filesystem::path& path,
                     const std::function<void(std::ostream&)>& write);

// Moves a file produced elsewhere (e.g. by a library that only writes to a path) into place
// atomically: `write(tmp_path)` fills a temporary sibling, which is then renamed to `path`.
void WriteFileAtomicVia(const std::filesystem::path& path,
                        const std::function<void(const std::filesystem::path&)>& write);

// Reads a whole file; throws Error naming the file when it cannot.
std::string ReadFile(const std::filesystem::path& path);

// A temporary name next to `path`, unique to this process and call.
std::filesystem::path TemporarySibling(const std::filesystem::path& path);

}  // namespace bodyspace::io
