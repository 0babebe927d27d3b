#include "io/json_flatten.h"

namespace bodyspace::io {
namespace {

void Flatten(const nlohmann::json& j, const std::string& prefix, std::size_t max_array,
             std::map<std::string, nlohmann::json>* out) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      Flatten(it.value(), prefix.empty() ? it.key() : prefix + "." + it.key(), max_array, out);
    }
  } else if (j.is_array() && j.size() <= max_array) {
    for (std::size_t i = 0; i < j.size(); ++i) {
      Flatten(j[i], prefix + "[" + std::to_string(i) + "]", max_array, out);
    }
  } else {
    (*out)[prefix] = j;
  }
}

}  // namespace

std::map<std::string, nlohmann::json> FlattenJson(const nlohmann::json& j,
                                                  const std::string& prefix,
                                                  std::size_t max_array) {
  std::map<std::string, nlohmann::json> out;
  Flatten(j, prefix, max_array, &out);
  return out;
}

}  // namespace bodyspace::io
