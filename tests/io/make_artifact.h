#pragma once

// A small artifact for the store's tests: one file of given content, made from given inputs.

#include <filesystem>
#include <string>
#include <vector>

#include "io/atomic_file.h"
#include "io/manifest.h"

namespace bodyspace::testing {

// An artifact of `kind` with one file of `content`, made from `inputs` (artifact directories).
inline std::filesystem::path MakeArtifact(const std::filesystem::path& dir, const std::string& kind,
                                          const std::string& content,
                                          const std::vector<std::filesystem::path>& inputs = {}) {
  io::ArtifactWriter w(dir, kind, false);
  io::WriteFileAtomic(w.PathFor("data.txt"), content);
  for (std::size_t i = 0; i < inputs.size(); ++i) w.AddInput("in" + std::to_string(i), inputs[i]);
  w.manifest().metrics = {{"size", content.size()}};
  return w.Commit();
}

}  // namespace bodyspace::testing
