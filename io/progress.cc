#include "io/progress.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace bodyspace::io {
namespace {

std::string FormatDuration(double s) {
  if (!(s >= 0.0) || s > 1e7) return "--:--";
  const long total = static_cast<long>(s + 0.5);
  char buf[32];
  if (total >= 3600) {
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", total / 3600, (total / 60) % 60, total % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%02ld:%02ld", total / 60, total % 60);
  }
  return buf;
}

}  // namespace

Progress::Progress(std::string label, std::int64_t total, double log_interval_s)
    : label_(std::move(label)),
      total_(total > 0 ? total : 1),
      log_interval_s_(log_interval_s),
      tty_(::isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {
  const char* q = std::getenv("BODYSPACE_QUIET");
  quiet_ = q != nullptr && std::strcmp(q, "0") != 0 && *q != '\0';
}

Progress::~Progress() {
  if (!finished_ && done_ > 0) Finish();
}

void Progress::Update(std::int64_t done, const std::string& note) {
  done_ = done;
  note_ = note;
  if (quiet_) return;
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_draw_).count();
  if (tty_ ? since >= 0.1 : since >= log_interval_s_) {
    last_draw_ = now;
    Draw(false);
  }
}

void Progress::Finish(const std::string& note) {
  if (finished_) return;
  finished_ = true;
  if (!note.empty()) note_ = note;
  done_ = total_;
  if (!quiet_) Draw(true);
}

void Progress::Draw(bool final) {
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double frac = std::min(1.0, static_cast<double>(done_) / static_cast<double>(total_));
  const double eta = frac > 0.0 ? elapsed * (1.0 - frac) / frac : -1.0;
  if (tty_) {
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(frac * kWidth);
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.resize(kWidth, '.');
    std::fprintf(stderr, "\r%s [%s] %3.0f%% %lld/%lld %s %s %s\033[K", label_.c_str(), bar.c_str(),
                 100.0 * frac, static_cast<long long>(done_), static_cast<long long>(total_),
                 final ? "in" : "ETA", FormatDuration(final ? elapsed : eta).c_str(),
                 note_.c_str());
    if (final) std::fputc('\n', stderr);
  } else {
    std::fprintf(stderr, "%s: %lld/%lld (%.0f%%) elapsed %s %s %s\n", label_.c_str(),
                 static_cast<long long>(done_), static_cast<long long>(total_), 100.0 * frac,
                 FormatDuration(elapsed).c_str(),
                 final ? "done" : ("ETA " + FormatDuration(eta)).c_str(), note_.c_str());
  }
  std::fflush(stderr);
}

}  // namespace bodyspace::io
