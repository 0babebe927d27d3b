#include "io/json_fields.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>

#include "io/atomic_file.h"
#include "io/error.h"

namespace bodyspace::io {

using nlohmann::json;

JsonFields::JsonFields(const json& j, std::string source, std::string path)
    : j_(j), source_(std::move(source)), path_(std::move(path)) {
  if (!j_.is_object()) {
    throw Error(source_ + ": " + (path_.empty() ? std::string("top level") : path_) +
                ": expected a JSON object");
  }
}

std::string JsonFields::Where(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

void JsonFields::Fail(const std::string& key, const std::string& problem) const {
  throw Error(source_ + ": " + Where(key) + ": " + problem);
}

bool JsonFields::Has(const std::string& key) const { return j_.contains(key); }

const json& JsonFields::Get(const std::string& key) const {
  auto it = j_.find(key);
  if (it == j_.end()) Fail(key, "missing");
  return *it;
}

JsonFields JsonFields::Child(const std::string& key) const {
  const json& v = Get(key);
  if (!v.is_object()) Fail(key, "expected an object");
  return JsonFields(v, source_, Where(key));
}

std::vector<JsonFields> JsonFields::Array(const std::string& key) const {
  const json& v = Get(key);
  if (!v.is_array()) Fail(key, "expected an array");
  std::vector<JsonFields> out;
  out.reserve(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::string where = Where(key) + "[" + std::to_string(i) + "]";
    if (!v[i].is_object()) throw Error(source_ + ": " + where + ": expected an object");
    out.emplace_back(v[i], source_, where);
  }
  return out;
}

std::string JsonFields::String(const std::string& key) const {
  const json& v = Get(key);
  if (!v.is_string()) Fail(key, "expected a string");
  return v.get<std::string>();
}

double JsonFields::Number(const std::string& key) const {
  const json& v = Get(key);
  if (!v.is_number()) Fail(key, "expected a number");
  const double x = v.get<double>();
  if (!std::isfinite(x)) Fail(key, "not a finite number");
  return x;
}

double JsonFields::NumberIn(const std::string& key, double lo, double hi) const {
  const double x = Number(key);
  if (x < lo || x > hi) {
    std::ostringstream s;
    s << "value " << x << " outside [" << lo << ", " << hi << "]";
    Fail(key, s.str());
  }
  return x;
}

int JsonFields::Int(const std::string& key) const {
  const json& v = Get(key);
  if (!v.is_number_integer()) Fail(key, "expected an integer");
  // get<int>() would wrap a wider integer silently (a width of 2^32 + 1 read as 1).
  const bool fits = v.is_number_unsigned()
                        ? v.get<std::uint64_t>() <= std::numeric_limits<int>::max()
                        : v.get<std::int64_t>() >= std::numeric_limits<int>::min() &&
                              v.get<std::int64_t>() <= std::numeric_limits<int>::max();
  if (!fits) Fail(key, "integer " + v.dump() + " outside the 32-bit range");
  return v.get<int>();
}

bool JsonFields::Bool(const std::string& key) const {
  const json& v = Get(key);
  if (!v.is_boolean()) Fail(key, "expected true or false");
  return v.get<bool>();
}

Eigen::VectorXd JsonFields::Vector(const std::string& key, int expected_size) const {
  const json& v = Get(key);
  if (!v.is_array())
    Fail(key, "expected an array of " + std::to_string(expected_size) + " numbers");
  if (expected_size >= 0 && static_cast<int>(v.size()) != expected_size) {
    Fail(key,
         "expected " + std::to_string(expected_size) + " numbers, got " + std::to_string(v.size()));
  }
  Eigen::VectorXd out(static_cast<Eigen::Index>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!v[i].is_number()) Fail(key, "element " + std::to_string(i) + " is not a number");
    out[static_cast<Eigen::Index>(i)] = v[i].get<double>();
    if (!std::isfinite(out[static_cast<Eigen::Index>(i)])) {
      Fail(key, "element " + std::to_string(i) + " is not finite");
    }
  }
  return out;
}

std::vector<std::string> JsonFields::Strings(const std::string& key) const {
  const json& v = Get(key);
  if (!v.is_array()) Fail(key, "expected an array of strings");
  std::vector<std::string> out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!v[i].is_string()) Fail(key, "element " + std::to_string(i) + " is not a string");
    out.push_back(v[i].get<std::string>());
  }
  return out;
}

void JsonFields::RequireFormat(const std::string& expected) const {
  if (!Has("format")) Fail("format", "missing format tag (expected \"" + expected + "\")");
  const json& v = j_.at("format");
  if (!v.is_string() || v.get<std::string>() != expected) {
    Fail("format", "wrong format tag " + v.dump() + ", expected \"" + expected + "\"");
  }
}

json ParseJson(const std::string& text, const std::string& source) {
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) {
    throw Error(source + ": empty file, expected JSON");
  }
  try {
    return json::parse(text);
  } catch (const json::exception& e) {
    // A syntax error (parse_error) or a number beyond double's range (out_of_range.406).
    std::string what = e.what();
    // nlohmann's text starts with "[json.exception.parse_error.101] "; keep the useful part.
    const auto pos = what.find("] ");
    if (pos != std::string::npos) what = what.substr(pos + 2);
    throw Error(source + ": invalid JSON (" + what + ")");
  }
}

json ReadJsonFile(const std::string& path) { return ParseJson(ReadFile(path), path); }

}  // namespace bodyspace::io
