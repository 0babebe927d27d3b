#include "hw/render_stage.h"

#include <nlohmann/json.hpp>

#include "hw/cell.h"
#include "io/error.h"
#include "io/manifest.h"

namespace bodyspace::hw {

bool RenderStageOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error != nullptr) *error = m;
    return false;
  };
  if (scene_path.empty()) return fail("scene: a scene file is required");
  if (out_dir.empty()) return fail("out: an output directory is required");
  std::string e;
  if (frames < 1 || frames > 30) return fail("frames: must be in 1..30 (a Kinect's second)");
  if (!render.IsValid(&e)) return fail("render." + e);
  if (!meshes.IsValid(&e)) return fail("meshes." + e);
  return true;
}

RenderSummary RunRenderStage(const RenderStageOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw Error("invalid options: " + error);
  const std::string cell_path =
      options.cell_path.empty() ? io::ReferenceCellPath() : options.cell_path;
  // The arms need their kinematics; without them the cell description is enough.
  io::CellDescription cell;
  std::vector<ArmCapsules> arms;
  if (options.with_arms) {
    const Cell loaded = Cell::Load(cell_path);
    cell = loaded.description();
    arms = ArmCapsulesAtHome(loaded);
  } else {
    cell = io::ReadCellDescription(cell_path);
  }
  const io::Scene scene = io::ReadScene(options.scene_path, cell.catalogue);

  // Claim the destination before the work, so an existing frame fails fast.
  io::ArtifactWriter writer(options.out_dir, io::kFrameKind, options.overwrite);
  io::Frame frame;
  const RenderSummary summary =
      RenderScene(options.render, options.meshes, cell, scene, arms, &frame);
  if (!summary.IsSuccess()) throw Error(summary.BriefReport());
  for (int k = 2; k <= options.frames; ++k) {
    RenderOptions more = options.render;
    more.seed = FrameSeed(options.render.seed, k);
    io::Frame next;
    const RenderSummary s = RenderScene(more, options.meshes, cell, scene, arms, &next);
    if (!s.IsSuccess()) throw Error(s.BriefReport());
    frame.more_depths.push_back(next.depth);
  }
  io::WriteFrameFiles(writer.PathFor(io::kFrameCameraFile).parent_path(), frame);
  writer.AddInput("cell", cell_path);
  writer.AddInput("scene", options.scene_path);

  const KinectOptions& k = options.render.kinect;
  io::Manifest& m = writer.manifest();
  m.producer.options = {{"cell", cell_path},
                        {"scene", options.scene_path},
                        {"noise", ToString(options.render.noise)},
                        {"seed", options.render.seed},
                        {"frames", options.frames},
                        {"with_arms", options.with_arms},
                        {"segments", options.meshes.segments},
                        {"kinect",
                         {{"axial_a_m", k.axial_a},
                          {"axial_b_per_m", k.axial_b},
                          {"lateral_sigma_px", k.lateral_sigma_px},
                          {"disparity_step_px", k.disparity_step_px},
                          {"baseline_m", k.baseline},
                          {"max_incidence_rad", k.max_incidence},
                          {"projector_shadow", k.projector_shadow}}}};
  m.metrics = {{"pixels", summary.pixels},
               {"valid_pixels", summary.valid_pixels},
               {"missed", summary.missed},
               {"out_of_range", summary.out_of_range},
               {"grazing", summary.grazing},
               {"shadowed", summary.shadowed},
               {"triangles", summary.triangles},
               {"objects", scene.objects.size()},
               {"primary_rays_s", summary.primary_time},
               {"shadow_rays_s", summary.shadow_time},
               {"total_s", summary.total_time}};
  writer.Commit();
  return summary;
}

}  // namespace bodyspace::hw
