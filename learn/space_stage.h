#pragma once

#include <optional>
#include <string>

#include "io/manifest.h"
#include "learn/space_map.h"
#include "learn/space_training.h"

namespace bodyspace::learn {

// `bodyspace train-space`: the TCP points of a babbling run (a PCD in time order, normally a
// babble artifact's tcp.pcd) in, a "space-map" artifact out: nodes.csv, edges.mtx, map.png
// (top view), growth.png (the map at the snapshot signal counts), and with an overlay map
// shared_workspace.png and reward.png; manifest.json carries the metrics.
struct TrainSpaceStageOptions {
  std::string cloud_path;  // PCD file, or a babble artifact directory (its tcp.pcd)
  std::string out_dir;     // artifact directory to create
  bool overwrite = false;  // replace an existing artifact
  SpaceTrainingOptions train;
  // The arm the points belong to; empty: the one the babble artifact's manifest names.
  std::string arm;
  // The cell that places the arm (its base y sets the reward field); empty: the reference cell.
  std::string cell_path;
  // Another arm's space-map artifact, for the shared-workspace and reward figures.
  std::string overlay_map;
  bool figures = true;

  bool IsValid(std::string* error) const;
};

// Throws Error on bad input (cloud, overlay, cell) or when the artifact cannot be written;
// returns the training summary (also for a run without a map, whose status says why).
SpaceTrainingSummary RunTrainSpaceStage(const TrainSpaceStageOptions& options);

// A space-map artifact with what its manifest says about it.
struct LoadedSpaceMap {
  SpaceMap map;
  io::Manifest manifest;
  std::string arm;                // empty when unknown
  std::optional<double> robot_y;  // m, the arm's base y, when known
};
LoadedSpaceMap LoadSpaceMapArtifact(const std::string& dir);

}  // namespace bodyspace::learn
