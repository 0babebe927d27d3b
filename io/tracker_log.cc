#include "io/tracker_log.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <string_view>
#include <vector>

#include "io/atomic_file.h"
#include "io/csv_row.h"
#include "io/error.h"

namespace bodyspace::io {

TrackerLog ReadTrackerLog(std::istream& in, const std::string& source) {
  std::string line;
  if (!std::getline(in, line))
    throw Error(source + ": empty file, expected the header \"" + std::string(kTrackerColumns) +
                "\"");
  if (TrimField(line) != kTrackerColumns) {
    throw Error(source + ":1: header must be exactly \"" + std::string(kTrackerColumns) +
                "\" (t in s on the UNIX clock, x y z in m), got \"" + std::string(TrimField(line)) +
                "\"");
  }
  static const char* kNames[4] = {"t", "x", "y", "z"};
  std::vector<double> values;
  int line_no = 1;
  double last_t = -INFINITY;
  CsvNumbers row;
  while (std::getline(in, line)) {
    ++line_no;
    std::string_view rest = TrimField(line);
    if (rest.empty()) continue;
    const std::string where = source + ":" + std::to_string(line_no);
    ParseCsvNumbers(rest, kNames, where, &row);
    for (int c = 0; c < 4; ++c) {
      const double v = row.values[c];
      const std::string_view field = row.fields[c];
      if (c == 0) {
        if (v <= last_t) throw Error(where + ": time does not increase");
        last_t = v;
      } else if (std::abs(v) > 10.0) {
        throw Error(where + ": " + kNames[c] + " = " + std::string(field) +
                    " more than 10 m from the origin (positions must be metres)");
      }
      values.push_back(v);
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
