#include "io/staging.h"

#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <string>
#include <vector>

#include "io/error.h"

namespace bodyspace::io {
namespace fs = std::filesystem;

namespace {

constexpr std::string_view kOldSuffix = ".old";

// This host and PID namespace: two containers may share a host name and a volume but never
// see each other's processes, so a PID means something only within its namespace.
const std::string& WriterToken() {
  static const std::string token = [] {
    char host[256] = {};
    if (::gethostname(host, sizeof(host) - 1) != 0) std::strcpy(host, "host");
    std::string t;
    for (const char* c = host; *c != '\0' && t.size() < 40; ++c) {
      t += std::isalnum(static_cast<unsigned char>(*c)) ? *c : '_';
    }
    struct stat ns {};
    if (::stat("/proc/self/ns/pid", &ns) == 0) t += "_" + std::to_string(ns.st_ino);
    return t;
  }();
  return token;
}

bool ProcessGone(long pid) { return ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH; }

// The PID of the writer of `rest` ("<writer>-<pid>-<n>") when <writer> is this one, else -1.
long OwnPid(std::string_view rest) {
  const std::size_t last = rest.rfind('-');
  if (last == std::string_view::npos || last == 0) return -1;
  const std::size_t mid = rest.rfind('-', last - 1);
  if (mid == std::string_view::npos || rest.substr(0, mid) != WriterToken()) return -1;
  const std::string_view pid = rest.substr(mid + 1, last - mid - 1);
  const std::string_view n = rest.substr(last + 1);
  auto digits = [](std::string_view s) {
    return !s.empty() && s.size() < 12 &&
           s.find_first_not_of("0123456789") == std::string_view::npos;
  };
  if (!digits(pid) || !digits(n)) return -1;
  return std::stol(std::string(pid));
}

}  // namespace

fs::path StagingSibling(const fs::path& path, std::string_view kind) {
  static std::atomic<unsigned> counter{0};
  fs::path name = path.filename();
  name += "." + std::string(kind) + "." + WriterToken() + "-" + std::to_string(::getpid()) + "-" +
          std::to_string(counter++);
  return path.parent_path() / name;
}

int RemoveStaleStaging(const fs::path& path) {
  std::error_code ec;
  const fs::path parent = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  const std::string base = path.filename().string();
  if (base.empty()) return 0;
  std::vector<fs::path> stale, old;
  for (fs::directory_iterator it(parent, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    for (std::string_view kind : {".tmp.", ".partial."}) {
      if (name.size() <= base.size() + kind.size() || name.compare(0, base.size(), base) != 0 ||
          name.compare(base.size(), kind.size(), kind) != 0) {
        continue;
      }
      std::string_view rest = std::string_view(name).substr(base.size() + kind.size());
      const bool is_old = rest.size() > kOldSuffix.size() &&
                          rest.substr(rest.size() - kOldSuffix.size()) == kOldSuffix;
      if (is_old) rest.remove_suffix(kOldSuffix.size());
      const long pid = OwnPid(rest);
      if (pid <= 0 || pid == ::getpid() || !ProcessGone(pid)) continue;
      (is_old ? old : stale).push_back(it->path());
    }
  }
  int done = 0;
  // The previous artifact first: it is whole (its writer died between the two renames), and
  // the name has nothing else.
  for (const fs::path& p : old) {
    std::error_code e;
    if (!fs::exists(path, e) && !e) {
      fs::rename(p, path, e);
    } else {
      fs::remove_all(p, e);
    }
    done += e ? 0 : 1;
  }
  for (const fs::path& p : stale) {
    std::error_code e;
    fs::remove_all(p, e);
    done += e ? 0 : 1;
  }
  return done;
}

void ReplaceAtomically(const fs::path& staged, const fs::path& path) {
  std::error_code ec;
  if (::renameat2(AT_FDCWD, staged.c_str(), AT_FDCWD, path.c_str(), RENAME_EXCHANGE) == 0) {
    fs::remove_all(staged, ec);  // now the old one; a kill here leaves a stale staging name
    return;
  }
  const int exchange_error = errno;
  if (exchange_error == ENOENT && fs::exists(staged, ec) && !fs::exists(path, ec)) {
    fs::rename(staged, path, ec);
    if (ec) throw Error(path.string() + ": cannot move into place: " + ec.message());
    return;
  }
  if (exchange_error != EINVAL && exchange_error != ENOSYS && exchange_error != EOPNOTSUPP) {
    throw Error(path.string() + ": cannot replace: " + std::strerror(exchange_error));
  }
  ReplaceByMovingAside(staged, path);
}

void ReplaceByMovingAside(const fs::path& staged, const fs::path& path) {
  // The old one aside first, so that `path` is never half old, half new.
  std::error_code ec;
  fs::path old = staged;
  old += kOldSuffix;
  fs::rename(path, old, ec);
  if (ec) throw Error(path.string() + ": cannot replace: " + ec.message());
  fs::rename(staged, path, ec);
  if (ec) {
    std::error_code back;
    fs::rename(old, path, back);
    throw Error(path.string() + ": cannot move into place: " + ec.message());
  }
  fs::remove_all(old, ec);
}

}  // namespace bodyspace::io
