#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace bodyspace::io {

// Progress of a long job on stderr: a bar with rate and ETA redrawn in place on a terminal, a
// plain log line at most every `log_interval` otherwise (CI logs, pipes). Quiet when disabled
// by BODYSPACE_QUIET=1.
class Progress {
 public:
  Progress(std::string label, std::int64_t total, double log_interval_s = 5.0);
  ~Progress();
  // `done` out of total; `note` is shown beside the bar (e.g. "rmse 0.83 mm").
  void Update(std::int64_t done, const std::string& note = "");
  void Finish(const std::string& note = "");

 private:
  void Draw(bool final);
  std::string label_;
  std::int64_t total_;
  std::int64_t done_ = 0;
  std::string note_;
  double log_interval_s_;
  bool tty_;
  bool quiet_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

}  // namespace bodyspace::io
