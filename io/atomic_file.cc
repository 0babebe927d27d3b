#include "io/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "io/error.h"
#include "io/staging.h"

namespace bodyspace::io {
namespace fs = std::filesystem;

fs::path TemporarySibling(const fs::path& path) { return StagingSibling(path, "tmp"); }

namespace {

void FsyncPath(const fs::path& path, bool directory) {
  int fd = ::open(path.c_str(), directory ? (O_RDONLY | O_DIRECTORY) : O_RDONLY);
  if (fd < 0) return;  // best effort: some file systems refuse directory fds
  ::fsync(fd);
  ::close(fd);
}

void EnsureParent(const fs::path& path) {
  const fs::path parent = path.parent_path();
  if (!parent.empty() && !fs::exists(parent)) {
    std::error_code ec;
    fs::create_directories(parent, ec);
    if (ec) throw Error(parent.string() + ": cannot create directory: " + ec.message());
  }
  // What a killed writer of this name left beside it goes before it can pile up.
  RemoveStaleStaging(path);
}

void RenameInto(const fs::path& tmp, const fs::path& path) {
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw Error(path.string() + ": cannot move the written file into place");
  }
  const fs::path parent = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  FsyncPath(parent, /*directory=*/true);
}

}  // namespace

void WriteFileAtomic(const fs::path& path, std::string_view content) {
  EnsureParent(path);
  const fs::path tmp = TemporarySibling(path);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw Error(path.string() + ": cannot open for writing: " + std::strerror(errno));
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    if (!out) {
      out.close();
      std::error_code ec;
      fs::remove(tmp, ec);
      throw Error(path.string() + ": write failed (disk full?)");
    }
  }
  FsyncPath(tmp, /*directory=*/false);
  RenameInto(tmp, path);
}

void WriteFileAtomic(const fs::path& path, const std::function<void(std::ostream&)>& write) {
  std::ostringstream buffer;
  write(buffer);
  WriteFileAtomic(path, buffer.str());
}

void WriteFileAtomicVia(const fs::path& path, const std::function<void(const fs::path&)>& write) {
  EnsureParent(path);
  const fs::path tmp = TemporarySibling(path);
  try {
    write(tmp);
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
  if (!fs::exists(tmp)) throw Error(path.string() + ": the writer produced no file");
  FsyncPath(tmp, /*directory=*/false);
  RenameInto(tmp, path);
}

std::string ReadFile(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(path.string() + ": no such file");
  if (fs::is_directory(path, ec)) throw Error(path.string() + ": is a directory, expected a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path.string() + ": cannot open: " + std::strerror(errno));
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) throw Error(path.string() + ": read error");
  return s.str();
}

}  // namespace bodyspace::io
