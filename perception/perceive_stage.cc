#include "perception/perceive_stage.h"

#include <filesystem>

#include "io/error.h"
#include "io/frame_format.h"
#include "perception/debug_overlay.h"

namespace bodyspace::perception {

bool PerceiveStageOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error != nullptr) *error = m;
    return false;
  };
  if (frame_dir.empty() == cloud_path.empty())
    return fail("give exactly one of --frame and --cloud");
  if (out_path.empty()) return fail("out: a scene file to write is required");
  if (!debug_png.empty() && frame_dir.empty()) {
    return fail("debug: the overlay needs the frame's colour image (--frame)");
  }
  std::string e;
  if (!perception.IsValid(&e)) return fail("perception." + e);
  return true;
}

PerceptionSummary RunPerceiveStage(const PerceiveStageOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw Error("invalid options: " + error);
  if (std::filesystem::exists(options.out_path) && !options.overwrite) {
    throw Error(options.out_path + ": already exists (pass --overwrite to replace it)");
  }
  const std::string cell_path =
      options.cell_path.empty() ? io::ReferenceCellPath() : options.cell_path;
  const io::CellDescription cell = io::ReadCellDescription(cell_path);
  io::Frame frame;
  io::Points3 points;
  if (!options.frame_dir.empty()) {
    io::ReadFrameOptions read;
    read.read_cloud = false;  // the depth image and camera model are the measurement
    frame = io::ReadFrame(options.frame_dir, read);
    points = FramePoints(frame);  // all its depth frames, fused
    Require(points.rows() > 0, options.frame_dir, "the depth image holds no valid pixel");
  } else {
    points = io::ReadPcd(options.cloud_path, /*drop_non_finite=*/true);
  }
  io::Scene scene;
  std::vector<Detection> detections;
  PerceptionSummary summary = RunPerception(options.perception, cell, points, &scene, &detections);
  summary.frames = frame.frames();
  if (!summary.IsSuccess()) throw Error(summary.BriefReport());
  io::WriteScene(options.out_path, scene);
  if (!options.debug_png.empty()) {
    io::WritePng(options.debug_png, DrawDetections(frame, cell.catalogue, detections));
  }
  return summary;
}

}  // namespace bodyspace::perception
