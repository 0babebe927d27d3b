#pragma once

#include <string>

#include "hw/render.h"

namespace bodyspace::hw {

// `bodyspace render`: a simulated RGB-D frame of a scene on the cell's tray, written as a
// "frame" artifact (io/frame_format.h).
struct RenderStageOptions {
  std::string cell_path;   // cell file; empty: the built-in reference cell
  std::string scene_path;  // bodyspace.scene/1 to render
  std::string out_dir;     // frame directory to create
  bool overwrite = false;  // replace an existing frame
  bool with_arms = false;  // draw the arms at their home configurations (needs their URDFs)
  // Depth frames of the same view, each with its own noise (seeds render.seed, render.seed +
  // 1, ...): the first is depth.png (and the colour image and cloud), the others depth_<k>.png.
  int frames = 1;
  RenderOptions render;
  SceneMeshOptions meshes;

  bool IsValid(std::string* error) const;
};

// Throws Error on bad inputs or when the artifact cannot be written.
RenderSummary RunRenderStage(const RenderStageOptions& options);

}  // namespace bodyspace::hw
