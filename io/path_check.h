#pragma once

#include <filesystem>
#include <string>
#include <system_error>

namespace bodyspace::io {

enum class PathKind { kAny, kFile, kDirectory };

// What keeps `path`, named by a file being read (a cell's URDF, a URDF's mesh, a manifest's
// file), from being used as `kind`; empty when nothing does. Unlike std::filesystem::exists it
// never throws: a path that cannot even be looked at (a name too long, no permission) is a
// problem of the input like a missing one, and the reader reports it with the file it read.
inline std::string PathProblem(const std::filesystem::path& path, PathKind kind) {
  std::error_code ec;
  const std::filesystem::file_status s = std::filesystem::status(path, ec);
  if (ec && ec != std::errc::no_such_file_or_directory && ec != std::errc::not_a_directory) {
    return "cannot be accessed (" + ec.message() + ")";
  }
  if (!std::filesystem::exists(s)) return "does not exist";
  if (kind == PathKind::kFile && !std::filesystem::is_regular_file(s)) return "is not a file";
  if (kind == PathKind::kDirectory && !std::filesystem::is_directory(s)) {
    return "is not a directory";
  }
  return "";
}

// std::filesystem::weakly_canonical without the exception: `path` itself when it fails.
inline std::filesystem::path CanonicalOrSelf(const std::filesystem::path& path) {
  std::error_code ec;
  std::filesystem::path c = std::filesystem::weakly_canonical(path, ec);
  return ec ? path : c;
}

}  // namespace bodyspace::io
