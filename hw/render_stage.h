#pragma once

#include <cstdint>
#include <string>

#include "hw/render.h"

namespace bodyspace::hw {

// The noise seed of depth frame k (1-based) of a view rendered with `seed`: frames of one view
// must not share noise, nor frames of views rendered with neighbouring seeds.
inline std::uint64_t FrameSeed(std::uint64_t seed, int k) {
  return seed + 1000003ull * static_cast<std::uint64_t>(k - 1);
}

// `bodyspace render`: a simulated RGB-D frame of a scene on the cell's tray, written as a
// "frame" artifact (io/frame_format.h).
struct RenderStageOptions {
  std::string cell_path;   // cell file; empty: the built-in reference cell
  std::string scene_path;  // bodyspace.scene/1 to render
  std::string out_dir;     // frame directory to create
  bool overwrite = false;  // replace an existing frame
  bool with_arms = false;  // draw the arms at their home configurations (needs their URDFs)
  // Depth frames of the same view, each with its own noise (FrameSeed(render.seed, k)): the
  // first is depth.png (and the colour image and cloud), the others depth_<k>.png.
  int frames = 1;
  RenderOptions render;
  SceneMeshOptions meshes;

  bool IsValid(std::string* error) const;
};

// Throws Error on bad inputs or when the artifact cannot be written.
RenderSummary RunRenderStage(const RenderStageOptions& options);

}  // namespace bodyspace::hw
