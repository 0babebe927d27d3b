#include "io/babble_log.h"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>
#include <vector>

#include "io/atomic_file.h"
#include "io/csv_row.h"
#include "io/error.h"
#include "io/manifest.h"

namespace bodyspace::io {

void BabbleLog::Resize(int n) {
  t.resize(n);
  q.resize(n, 6);
  tcp.resize(n, 3);
  flange.resize(n, 3);
}

namespace {

constexpr int kColumns = 13;

}  // namespace

BabbleLog ReadBabbleLog(std::istream& in, const std::string& source,
                        const std::optional<JointBounds>& bounds) {
  std::string line;
  if (!std::getline(in, line)) throw Error(source + ": empty file, expected a babbling log header");
  if (TrimField(line) != kBabbleColumns) {
    throw Error(source + ":1: header must be exactly \"" + std::string(kBabbleColumns) +
                "\", got \"" + std::string(TrimField(line)) + "\"");
  }
  std::vector<double> values;
  values.reserve(1 << 16);
  int line_no = 1;
  double last_t = -INFINITY;
  static const char* kNames[kColumns] = {"t",        "q1",       "q2",      "q3",    "q4",
                                         "q5",       "q6",       "tcp_x",   "tcp_y", "tcp_z",
                                         "flange_x", "flange_y", "flange_z"};
  CsvNumbers row;
  while (std::getline(in, line)) {
    ++line_no;
    std::string_view rest = TrimField(line);
    if (rest.empty()) continue;
    const std::string where = source + ":" + std::to_string(line_no);
    ParseCsvNumbers(rest, kNames, where, &row);
    for (int c = 0; c < kColumns; ++c) {
      const double v = row.values[c];
      const std::string_view field = row.fields[c];
      if (c >= 1 && c <= 6) {
        if (std::abs(v) > 2 * M_PI) {
          throw Error(where + ": " + kNames[c] + " = " + std::string(field) +
                      " beyond +-2 pi (joint angles must be radians)");
        }
        if (bounds && (v < bounds->lower[c - 1] - 1e-9 || v > bounds->upper[c - 1] + 1e-9)) {
          std::ostringstream s;
          s << where << ": " << kNames[c] << " = " << v << " rad outside the joint range ["
            << bounds->lower[c - 1] << ", " << bounds->upper[c - 1] << "]";
          throw Error(s.str());
        }
      } else if (c >= 7 && std::abs(v) > 10.0) {
        throw Error(where + ": " + kNames[c] + " = " + std::string(field) +
                    " more than 10 m from the origin (positions must be metres)");
      }
      if (c == 0) {
        if (v < last_t) throw Error(where + ": time goes backwards");
        last_t = v;
      }
      values.push_back(v);
    }
  }
  if (in.bad()) throw Error(source + ": read error");
  const int n = static_cast<int>(values.size() / kColumns);
  if (n == 0) throw Error(source + ": no samples after the header");
  BabbleLog log;
  log.Resize(n);
  for (int i = 0; i < n; ++i) {
    const double* row = values.data() + static_cast<std::size_t>(i) * kColumns;
    log.t[i] = row[0];
    for (int k = 0; k < 6; ++k) log.q(i, k) = row[1 + k];
    for (int k = 0; k < 3; ++k) log.tcp(i, k) = row[7 + k];
    for (int k = 0; k < 3; ++k) log.flange(i, k) = row[10 + k];
  }
  return log;
}

BabbleLog ReadBabbleLog(const std::string& path, const std::optional<JointBounds>& bounds) {
  std::ifstream in(path);
  if (!in) {
    ReadFile(path);  // throws the precise reason (missing, directory, permissions)
    throw Error(path + ": cannot open");
  }
  return ReadBabbleLog(in, path, bounds);
}

void WriteBabbleLog(std::ostream& out, const BabbleLog& log) {
  std::string buf;
  buf.reserve(static_cast<std::size_t>(log.size()) * 200 + 128);
  buf += kBabbleColumns;
  buf += '\n';
  char num[32];
  auto put = [&](double v, char sep) {
    const auto r = std::to_chars(num, num + sizeof num, v);
    buf.append(num, r.ptr);
    buf += sep;
  };
  for (int i = 0; i < log.size(); ++i) {
    put(log.t[i], ',');
    for (int k = 0; k < 6; ++k) put(log.q(i, k), ',');
    for (int k = 0; k < 3; ++k) put(log.tcp(i, k), ',');
    for (int k = 0; k < 3; ++k) put(log.flange(i, k), k == 2 ? '\n' : ',');
  }
  out << buf;
}

void WriteBabbleLog(const std::string& path, const BabbleLog& log) {
  WriteFileAtomic(path, [&](std::ostream& out) { WriteBabbleLog(out, log); });
}

BabbleLog ReadBabbleInput(const std::string& path, std::string* arm) {
  if (arm) arm->clear();
  if (std::filesystem::is_directory(path)) {
    const Manifest manifest = ReadAndVerifyArtifact(path, "babble");
    if (arm && manifest.metrics.contains("arm") && manifest.metrics["arm"].is_string()) {
      *arm = manifest.metrics["arm"].get<std::string>();
    }
    return ReadBabbleLog((std::filesystem::path(path) / "babble.csv").string());
  }
  if (!std::filesystem::exists(path)) throw Error(path + ": no such babble log or artifact");
  return ReadBabbleLog(path);
}

}  // namespace bodyspace::io
