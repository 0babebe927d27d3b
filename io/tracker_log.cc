#include "io/tracker_log.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <string_view>
#include <vector>

#include "io/atomic_file.h"
#include "io/error.h"

namespace bodyspace::io {

namespace {

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.back() == '\r' || s.back() == ' ' || s.back() == '\t'))
    s.remove_suffix(1);
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  return s;
}

}  // namespace

TrackerLog ReadTrackerLog(std::istream& in, const std::string& source) {
  std::string line;
  if (!std::getline(in, line))
    throw Error(source + ": empty file, expected the header \"" + std::string(kTrackerColumns) +
                "\"");
  if (Trim(line) != kTrackerColumns) {
    throw Error(source + ":1: header must be exactly \"" + std::string(kTrackerColumns) +
                "\" (t in s on the UNIX clock, x y z in m), got \"" + std::string(Trim(line)) +
                "\"");
  }
  static const char* kNames[4] = {"t", "x", "y", "z"};
  std::vector<double> values;
  int line_no = 1;
  double last_t = -INFINITY;
  while (std::getline(in, line)) {
    ++line_no;
    std::string_view rest = Trim(line);
    if (rest.empty()) continue;
    const std::string where = source + ":" + std::to_string(line_no);
    for (int c = 0; c < 4; ++c) {
      const auto comma = rest.find(',');
      if (c < 3 && comma == std::string_view::npos) {
        throw Error(where + ": expected 4 columns, got " + std::to_string(c + 1));
      }
      const std::string_view field = Trim(c < 3 ? rest.substr(0, comma) : rest);
      if (c == 3 && field.find(',') != std::string_view::npos) {
        throw Error(where + ": more than 4 columns");
      }
      double v = 0.0;
      const auto [ptr, ec] = std::from_chars(field.data(), field.data() + field.size(), v);
      if (ec != std::errc() || ptr != field.data() + field.size()) {
        throw Error(where + ": column " + kNames[c] + ": \"" + std::string(field) +
                    "\" is not a number");
      }
      if (!std::isfinite(v)) throw Error(where + ": column " + kNames[c] + " is NaN or infinite");
      if (c == 0) {
        if (v <= last_t) throw Error(where + ": time does not increase");
        last_t = v;
      } else if (std::abs(v) > 10.0) {
        throw Error(where + ": " + kNames[c] + " = " + std::string(field) +
                    " more than 10 m from the origin (positions must be metres)");
      }
      values.push_back(v);
      if (c < 3) rest = rest.substr(comma + 1);
    }
  }
  if (in.bad()) throw Error(source + ": read error");
  const int n = static_cast<int>(values.size() / 4);
  if (n < 2) throw Error(source + ": fewer than 2 samples after the header");
  TrackerLog log;
  log.t.resize(n);
  log.p.resize(n, 3);
  for (int i = 0; i < n; ++i) {
    log.t[i] = values[static_cast<std::size_t>(4 * i)];
    for (int k = 0; k < 3; ++k) log.p(i, k) = values[static_cast<std::size_t>(4 * i + 1 + k)];
  }
  return log;
}

TrackerLog ReadTrackerLog(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    ReadFile(path);  // throws the precise reason
    throw Error(path + ": cannot open");
  }
  return ReadTrackerLog(in, path);
}

void WriteHostTimes(const std::string& path, const std::vector<double>& host_time) {
  WriteFileAtomic(path, [&](std::ostream& out) {
    out.precision(17);
    out << "host_time_s\n";
    for (double t : host_time) out << t << "\n";
  });
}

}  // namespace bodyspace::io
