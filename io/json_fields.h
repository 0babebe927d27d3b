#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace bodyspace::io {

// Validated access to JSON fields. Every failure throws Error("<source>: <path>: <problem>"),
// e.g. "scene.json: objects[2].position: expected 3 numbers, got 2".
class JsonFields {
 public:
  JsonFields(const nlohmann::json& j, std::string source, std::string path = "");

  const nlohmann::json& raw() const { return j_; }
  const std::string& path() const { return path_; }
  bool Has(const std::string& key) const;
  JsonFields Child(const std::string& key) const;  // required object
  std::vector<JsonFields> Array(const std::string& key) const;  // required array of objects

  std::string String(const std::string& key) const;
  double Number(const std::string& key) const;  // finite
  double NumberIn(const std::string& key, double lo, double hi) const;
  int Int(const std::string& key) const;
  bool Bool(const std::string& key) const;
  Eigen::VectorXd Vector(const std::string& key, int expected_size) const;  // finite numbers
  std::vector<std::string> Strings(const std::string& key) const;

  // The format tag must equal `expected`.
  void RequireFormat(const std::string& expected) const;
  [[noreturn]] void Fail(const std::string& key, const std::string& problem) const;

 private:
  const nlohmann::json& Get(const std::string& key) const;
  std::string Where(const std::string& key) const;

  const nlohmann::json& j_;
  std::string source_;
  std::string path_;
};

// Parses JSON text, naming `source` and the position on a syntax error.
nlohmann::json ParseJson(const std::string& text, const std::string& source);
nlohmann::json ReadJsonFile(const std::string& path);

}  // namespace bodyspace::io
