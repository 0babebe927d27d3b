#include "io/csv_row.h"

#include <charconv>
#include <cmath>

#include "io/error.h"

namespace bodyspace::io {

std::string_view TrimField(std::string_view s) {
  while (!s.empty() && (s.back() == '\r' || s.back() == ' ' || s.back() == '\t'))
    s.remove_suffix(1);
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  return s;
}

std::string CsvWhere(const std::string& source, int line) {
  return source + ":" + std::to_string(line);
}

void ReadCsvHeader(std::istream& in, std::string_view header, const std::string& source,
                   const std::string& rows, int* line_no) {
  std::string line;
  while (std::getline(in, line)) {
    ++*line_no;
    const std::string_view t = TrimField(line);
    if (t.empty()) continue;
    Require(t == header, CsvWhere(source, *line_no),
            "expected the header \"" + std::string(header) + "\", got \"" + std::string(t) + "\"");
    return;
  }
  throw Error(source + ": empty file: expected the header \"" + std::string(header) + "\" and " +
              rows);
}

void ParseCsvNumbers(std::string_view row, std::span<const char* const> names,
                     const std::string& where, CsvNumbers* out) {
  const int columns = static_cast<int>(names.size());
  out->values.clear();
  out->fields.clear();
  std::string_view rest = TrimField(row);
  for (int c = 0; c < columns; ++c) {
    const auto comma = rest.find(',');
    if (c < columns - 1 && comma == std::string_view::npos) {
      throw Error(where + ": expected " + std::to_string(columns) + " columns, got " +
                  std::to_string(c + 1));
    }
    const std::string_view field = TrimField(c < columns - 1 ? rest.substr(0, comma) : rest);
    if (c == columns - 1 && field.find(',') != std::string_view::npos) {
      throw Error(where + ": more than " + std::to_string(columns) + " columns");
    }
    double v = 0.0;
    const auto [ptr, ec] = std::from_chars(field.data(), field.data() + field.size(), v);
    if (ec != std::errc() || ptr != field.data() + field.size()) {
      throw Error(where + ": column " + names[c] + ": \"" + std::string(field) +
                  "\" is not a number");
    }
    if (!std::isfinite(v)) throw Error(where + ": column " + names[c] + " is NaN or infinite");
    out->values.push_back(v);
    out->fields.push_back(field);
    if (c < columns - 1) rest = rest.substr(comma + 1);
  }
}

}  // namespace bodyspace::io
