#pragma once

#include <cstddef>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

namespace bodyspace::io {

// Nested JSON flattened to "a.b[2].c" -> leaf, so two documents (two artifacts' options and
// metrics, a run and its regression baseline) can be compared key by key. Object members join
// with "." (no leading "." when `prefix` is empty), array elements with "[i]". Arrays longer
// than `max_array` (training curves, histories) are not expanded: they are one leaf holding the
// whole array, which the caller may show briefly or skip. Leaves are scalars, null or such
// arrays; an empty object or array leaves nothing.
std::map<std::string, nlohmann::json> FlattenJson(const nlohmann::json& j,
                                                  const std::string& prefix = "",
                                                  std::size_t max_array = 8);

}  // namespace bodyspace::io
