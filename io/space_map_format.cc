#include "io/space_map_format.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <iomanip>
#include <sstream>
#include <unordered_set>
#include <utility>

#include "io/atomic_file.h"
#include "io/csv_row.h"
#include "io/error.h"

namespace bodyspace::io {
namespace {

constexpr double kMaxCoordinate = 10.0;  // m; anything farther is not a cell of ours

std::string Where(const std::string& source, int line) {
  return source + ":" + std::to_string(line);
}

// Strict number parsing: the whole field must be a number.
bool ParseDouble(std::string_view field, double* value) {
  field = TrimField(field);
  if (field.empty()) return false;
  if (field.front() == '+') field.remove_prefix(1);
  const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), *value);
  return ec == std::errc() && end == field.data() + field.size();
}

bool ParseInt64(std::string_view field, std::int64_t* value) {
  field = TrimField(field);
  if (field.empty()) return false;
  const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), *value);
  return ec == std::errc() && end == field.data() + field.size();
}

std::vector<std::string_view> SplitWhitespace(std::string_view s) {
  std::vector<std::string_view> out;
  size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    size_t j = i;
    while (j < s.size() && !std::isspace(static_cast<unsigned char>(s[j]))) ++j;
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}

std::string Lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

std::uint64_t EdgeKey(int a, int b) {
  const auto lo = static_cast<std::uint64_t>(std::min(a, b));
  const auto hi = static_cast<std::uint64_t>(std::max(a, b));
  return (hi << 32) | lo;
}

// The checks the reader applies, for the writer to refuse a map it could not read back.
void CheckEdges(int num_nodes, const std::vector<SpaceMapEdge>& edges, const std::string& where) {
  std::unordered_set<std::uint64_t> seen;
  seen.reserve(edges.size() * 2);
  for (size_t k = 0; k < edges.size(); ++k) {
    const SpaceMapEdge& e = edges[k];
    const std::string field = where + ": edge " + std::to_string(k) + " (" + std::to_string(e.a) +
                              ", " + std::to_string(e.b) + ")";
    Require(e.a >= 0 && e.a < num_nodes && e.b >= 0 && e.b < num_nodes, field,
            "neuron index outside 0.." + std::to_string(num_nodes - 1));
    Require(e.a != e.b, field, "a neuron cannot connect to itself");
    Require(e.age >= 0, field, "negative age " + std::to_string(e.age));
    Require(seen.insert(EdgeKey(e.a, e.b)).second, field, "edge listed twice");
  }
}

}  // namespace

void WriteSpaceMapNodes(std::ostream& out, const Points3& nodes) {
  out << "x,y,z\n";
  // 9 decimals of a metre is a nanometre: far below any learnt weight's meaning, and exact
  // enough that a round trip reproduces the map's distances to 1e-9 m.
  out << std::fixed << std::setprecision(9);
  for (Eigen::Index i = 0; i < nodes.rows(); ++i) {
    out << nodes(i, 0) << ',' << nodes(i, 1) << ',' << nodes(i, 2) << '\n';
  }
}

Points3 ReadSpaceMapNodes(std::istream& in, const std::string& source) {
  std::string line;
  int line_no = 0;
  // Header: the format tag of the CSV.
  ReadCsvHeader(in, "x,y,z", source, "one row per neuron", &line_no);
  std::vector<Eigen::Vector3d> rows;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string_view t = TrimField(line);
    if (t.empty()) continue;
    std::vector<std::string_view> fields;
    size_t start = 0;
    while (true) {
      const size_t comma = t.find(',', start);
      fields.push_back(t.substr(start, comma == std::string_view::npos ? t.npos : comma - start));
      if (comma == std::string_view::npos) break;
      start = comma + 1;
    }
    Require(fields.size() == 3, Where(source, line_no),
            "expected 3 fields (x,y,z), got " + std::to_string(fields.size()));
    Eigen::Vector3d p;
    static constexpr const char* kNames[3] = {"x", "y", "z"};
    for (int c = 0; c < 3; ++c) {
      Require(
          ParseDouble(fields[c], &p[c]), Where(source, line_no),
          std::string("field ") + kNames[c] + ": not a number: \"" + std::string(fields[c]) + "\"");
      Require(std::isfinite(p[c]), Where(source, line_no),
              std::string("field ") + kNames[c] + ": not finite");
      Require(std::abs(p[c]) <= kMaxCoordinate, Where(source, line_no),
              std::string("field ") + kNames[c] + ": " + std::string(TrimField(fields[c])) +
                  " m is more than 10 m from the origin (positions are in metres)");
    }
    rows.push_back(p);
  }
  Require(!rows.empty(), source, "no neurons: the map needs at least one row after the header");
  Points3 nodes(static_cast<Eigen::Index>(rows.size()), 3);
  for (size_t i = 0; i < rows.size(); ++i) nodes.row(static_cast<Eigen::Index>(i)) = rows[i];
  return nodes;
}

void WriteSpaceMapEdges(std::ostream& out, int num_nodes, const std::vector<SpaceMapEdge>& edges) {
  CheckEdges(num_nodes, edges, "WriteSpaceMapEdges");
  std::vector<SpaceMapEdge> sorted = edges;
  // Lower triangle (row > column), column-major order as CHOLMOD and SciPy write.
  for (SpaceMapEdge& e : sorted) {
    if (e.a < e.b) std::swap(e.a, e.b);
  }
  std::sort(sorted.begin(), sorted.end(), [](const SpaceMapEdge& l, const SpaceMapEdge& r) {
    return l.b != r.b ? l.b < r.b : l.a < r.a;
  });
  out << "%%MatrixMarket matrix coordinate real symmetric\n";
  out << "% " << kSpaceMapFormat << ": lateral connections of a growing neural gas; value = age\n";
  out << num_nodes << ' ' << num_nodes << ' ' << sorted.size() << '\n';
  for (const SpaceMapEdge& e : sorted) {
    out << (e.a + 1) << ' ' << (e.b + 1) << ' ' << e.age << '\n';
  }
}

std::vector<SpaceMapEdge> ReadSpaceMapEdges(std::istream& in, const std::string& source,
                                            int expected_nodes) {
  std::string line;
  int line_no = 0;
  if (!std::getline(in, line))
    throw Error(source + ": empty file: expected a Matrix Market banner");
  ++line_no;
  {
    const std::vector<std::string_view> banner = SplitWhitespace(line);
    Require(banner.size() == 5 && Lower(banner[0]) == "%%matrixmarket", Where(source, line_no),
            "expected the banner \"%%MatrixMarket matrix coordinate real symmetric\", got \"" +
                std::string(TrimField(line)) + "\"");
    Require(Lower(banner[1]) == "matrix" && Lower(banner[2]) == "coordinate",
            Where(source, line_no), "expected a sparse \"matrix coordinate\" file");
    const std::string field = Lower(banner[3]);
    Require(field == "real" || field == "integer", Where(source, line_no),
            "expected real or integer values (edge ages), got \"" + std::string(banner[3]) + "\"");
    Require(Lower(banner[4]) == "symmetric", Where(source, line_no),
            "expected a symmetric matrix (lateral connections are undirected), got \"" +
                std::string(banner[4]) + "\"");
  }
  // Comments, then the size line.
  std::vector<std::string_view> size_fields;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string_view t = TrimField(line);
    if (t.empty() || t.front() == '%') continue;
    size_fields = SplitWhitespace(t);
    break;
  }
  Require(size_fields.size() == 3, Where(source, line_no),
          "expected the size line \"rows columns entries\"");
  std::int64_t rows = 0, cols = 0, entries = 0;
  Require(ParseInt64(size_fields[0], &rows) && ParseInt64(size_fields[1], &cols) &&
              ParseInt64(size_fields[2], &entries),
          Where(source, line_no), "size line: expected three integers");
  Require(rows == cols, Where(source, line_no),
          "the connection matrix must be square, got " + std::to_string(rows) + " x " +
              std::to_string(cols));
  Require(rows >= 1 && rows <= (1 << 24), Where(source, line_no),
          "implausible neuron count " + std::to_string(rows));
  if (expected_nodes >= 0) {
    Require(rows == expected_nodes, Where(source, line_no),
            "the matrix is " + std::to_string(rows) + " x " + std::to_string(rows) +
                " but the map has " + std::to_string(expected_nodes) +
                " neurons (nodes.csv and edges.mtx do not belong together)");
  }
  const std::int64_t max_entries = rows * (rows - 1) / 2;
  Require(entries >= 0 && entries <= max_entries, Where(source, line_no),
          "entry count " + std::to_string(entries) + " outside 0.." + std::to_string(max_entries));
  const int n = static_cast<int>(rows);
  std::vector<SpaceMapEdge> edges;
  // The announced count only bounds the entries; reserving it would let a one-line file ask
  // for terabytes (a 2^24-neuron map may announce 10^14 entries).
  const auto reserve = static_cast<size_t>(std::min<std::int64_t>(entries, 1 << 16));
  edges.reserve(reserve);
  std::unordered_set<std::uint64_t> seen;
  seen.reserve(reserve * 2);
  while (std::getline(in, line)) {
    ++line_no;
    const std::string_view t = TrimField(line);
    if (t.empty() || t.front() == '%') continue;
    const std::string where = Where(source, line_no);
    Require(static_cast<std::int64_t>(edges.size()) < entries, where,
            "more entries than the " + std::to_string(entries) + " the size line announces");
    const std::vector<std::string_view> f = SplitWhitespace(t);
    Require(f.size() == 3, where,
            "expected \"row column age\", got " + std::to_string(f.size()) + " fields");
    std::int64_t i = 0, j = 0;
    double age = 0.0;
    Require(ParseInt64(f[0], &i) && ParseInt64(f[1], &j), where, "row and column must be integers");
    Require(i >= 1 && i <= n && j >= 1 && j <= n, where,
            "index (" + std::to_string(i) + ", " + std::to_string(j) + ") outside 1.." +
                std::to_string(n));
    Require(i != j, where,
            "diagonal entry (" + std::to_string(i) + "): a neuron cannot connect to itself");
    Require(ParseDouble(f[2], &age), where, "age: not a number: \"" + std::string(f[2]) + "\"");
    Require(std::isfinite(age), where, "age: not finite");
    Require(age >= 0.0 && age <= 2e9 && age == std::floor(age), where,
            "age " + std::string(f[2]) + ": expected a non-negative whole number of signals");
    const int a = static_cast<int>(i - 1), b = static_cast<int>(j - 1);
    Require(seen.insert(EdgeKey(a, b)).second, where,
            "edge (" + std::to_string(i) + ", " + std::to_string(j) +
                ") stored twice (a symmetric file stores each edge once)");
    edges.push_back({a, b, static_cast<int>(age)});
  }
  Require(static_cast<std::int64_t>(edges.size()) == entries, source,
          "truncated: the size line announces " + std::to_string(entries) + " entries, found " +
              std::to_string(edges.size()));
  return edges;
}

void WriteSpaceMapFiles(const std::filesystem::path& dir, const SpaceMapFiles& map) {
  const int n = static_cast<int>(map.nodes.rows());
  Require(n >= 1, dir.string(), "refusing to write a space map without neurons");
  Require(map.nodes.allFinite(), dir.string(), "refusing to write non-finite neuron weights");
  CheckEdges(n, map.edges, dir.string());
  WriteFileAtomic(dir / kSpaceMapNodesFile,
                  [&](std::ostream& out) { WriteSpaceMapNodes(out, map.nodes); });
  WriteFileAtomic(dir / kSpaceMapEdgesFile,
                  [&](std::ostream& out) { WriteSpaceMapEdges(out, n, map.edges); });
}

SpaceMapFiles ReadSpaceMapFiles(const std::filesystem::path& dir) {
  SpaceMapFiles map;
  {
    const std::filesystem::path path = dir / kSpaceMapNodesFile;
    std::istringstream in(ReadFile(path));
    map.nodes = ReadSpaceMapNodes(in, path.string());
  }
  {
    const std::filesystem::path path = dir / kSpaceMapEdgesFile;
    std::istringstream in(ReadFile(path));
    map.edges = ReadSpaceMapEdges(in, path.string(), static_cast<int>(map.nodes.rows()));
  }
  return map;
}

SpaceMapFiles ReadSpaceMapArtifact(const std::filesystem::path& dir, Manifest* manifest) {
  Manifest m = ReadAndVerifyArtifact(dir, kSpaceMapKind);
  const std::string where = (dir / kManifestFileName).string();
  Require(m.metrics.is_object() && m.metrics.contains("format") && m.metrics["format"].is_string(),
          where, "metrics.format: missing (expected \"" + std::string(kSpaceMapFormat) + "\")");
  const std::string format = m.metrics["format"].get<std::string>();
  Require(format == kSpaceMapFormat, where,
          "metrics.format: \"" + format + "\" is not \"" + kSpaceMapFormat + "\"");
  SpaceMapFiles map = ReadSpaceMapFiles(dir);
  if (m.metrics.contains("neurons") && m.metrics["neurons"].is_number_integer()) {
    Require(m.metrics["neurons"].get<std::int64_t>() == map.nodes.rows(), where,
            "metrics.neurons is " + std::to_string(m.metrics["neurons"].get<std::int64_t>()) +
                " but nodes.csv has " + std::to_string(map.nodes.rows()) + " rows");
  }
  if (manifest != nullptr) *manifest = std::move(m);
  return map;
}

}  // namespace bodyspace::io
