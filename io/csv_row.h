#pragma once

#include <istream>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace bodyspace::io {

// `s` without surrounding blanks and a trailing '\r' (files written on Windows).
std::string_view TrimField(std::string_view s);

// "source:line", how every CSV reader names where a problem is.
std::string CsvWhere(const std::string& source, int line);

// Reads up to the first non-blank line of `in` and requires it to be `header` (after
// TrimField); `line_no` counts the lines read. Throws Error naming `source` (and the line):
// "empty file: expected the header ... and <rows>" without one, "expected the header ..., got
// ..." for another.
void ReadCsvHeader(std::istream& in, std::string_view header, const std::string& source,
                   const std::string& rows, int* line_no);

// One row of a numeric CSV file: exactly names.size() comma-separated fields, each a whole,
// finite number. Throws Error prefixed with `where` (file:line) naming the column otherwise.
// `fields` keeps each field's text, for the caller's own range messages.
struct CsvNumbers {
  std::vector<double> values;
  std::vector<std::string_view> fields;
};
void ParseCsvNumbers(std::string_view row, std::span<const char* const> names,
                     const std::string& where, CsvNumbers* out);

}  // namespace bodyspace::io
