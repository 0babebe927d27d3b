#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "learn/gng.h"
#include "learn/space_map.h"
#include "learn/space_metrics.h"

namespace bodyspace::learn {

// The order signals are presented in.
enum class SignalOrder {
  kAuto,       // the strategy's own: time order for the paper's, shuffled for Fritzke's
  kTimeOrder,  // as babbled (the paper's online learning)
  kShuffled,   // a fresh permutation each pass (Fritzke's i.i.d. signals)
};
const char* ToString(SignalOrder order);
bool ParseSignalOrder(const std::string& text, SignalOrder* order);

// Learning one arm's space map from its babbling TCP points.
struct SpaceTrainingOptions {
  GngOptions gng;
  // Points higher than this above the tray (world z, m) are dropped: the map covers the layer
  // where parts lie and are handed over, as the original maps did (z 0.014-0.141 m).
  double max_height = 0.15;
  // Share of the points kept out of training to measure coverage, in [0, 0.5].
  double holdout_fraction = 0.1;
  // Points are held out in runs of this many successive samples. 1: single points; the
  // interpolation never bridges a held-out point, so none leaks into training. Longer runs
  // hold out whole pieces of movement: stricter, and noisier with a 10 % share of one log.
  int holdout_block = 1;
  // Babbling samples are points on continuous movements, so signals are also taken along the
  // segment between successive samples every interpolation_step (m; 0: the samples only).
  // With a 10 Hz log the samples lie 2-10 cm apart, too few for competitive Hebbian learning
  // to find the neighbours of every neuron (topographic error).
  double interpolation_step = 0.02;
  // Successive samples farther apart than this (m) are not joined: a gap (the arm left the
  // layer, a pause), not a movement.
  double max_segment = 0.1;
  // Passes over the data: at least min_signals signals (and what the strategy needs), then
  // until a pass grows the map by less than stationary_growth of its size (the paper's "quasi
  // stationary" map), at most max_epochs passes.
  std::int64_t min_signals = 10000;
  double stationary_growth = 0.02;
  int max_epochs = 30;
  SignalOrder order = SignalOrder::kAuto;
  // Signal counts at which to keep a copy of the growing map (paper Fig. 3c).
  std::vector<std::int64_t> snapshot_signals = {500, 1000, 2000, 5000, 10000};
  bool show_progress = true;

  bool IsValid(std::string* error) const;
};

enum class SpaceTrainingStatus { kNotRun, kSuccess, kInvalidOptions, kNoData };
const char* ToString(SpaceTrainingStatus status);

struct GrowthSnapshot {
  std::int64_t signals = 0;
  SpaceMap map;
};

struct SpaceTrainingSummary {
  SpaceTrainingStatus status = SpaceTrainingStatus::kNotRun;
  std::string message;
  GngStrategy strategy = GngStrategy::kPaper;
  SignalOrder order = SignalOrder::kTimeOrder;

  int input_points = 0;                // given
  int layer_points = 0;                // at most max_height above the tray
  int training_points = 0;             // of those, learnt from
  int holdout_points = 0;              // of those, kept out
  std::int64_t signals_per_epoch = 0;  // training points plus interpolated signals
  std::int64_t signals = 0;
  int epochs = 0;
  bool stationary = false;         // stopped because a pass barely grew the map
  double last_epoch_growth = 0.0;  // neurons added by the last pass / neurons
  GngCounters counters;
  // What the strategy derived from the data (the paper's sigma_e when automatic).
  nlohmann::json gng_parameters = nlohmann::json::object();

  SpaceMapMetrics training_metrics;  // against the training points
  SpaceMapMetrics holdout_metrics;   // against the held-out points (coverage)

  double training_time_s = 0.0;  // the learning passes only
  double metrics_time_s = 0.0;
  double total_time_s = 0.0;

  bool IsUsable() const { return status == SpaceTrainingStatus::kSuccess; }
  std::string BriefReport() const;
  std::string FullReport() const;
  // The manifest's metrics of a space map.
  nlohmann::json MetricsJson() const;
};

// Learns `map` from babbling TCP points in time order (m, world frame). `growth`, when not
// null, receives the snapshots of options.snapshot_signals that were reached. Returns a summary
// whose status says why no map was made (invalid options, no points in the layer); never
// throws for bad options. Deterministic for options.gng.seed.
SpaceTrainingSummary RunSpaceTraining(const SpaceTrainingOptions& options, const Points3& points,
                                      SpaceMap* map, std::vector<GrowthSnapshot>* growth = nullptr);

}  // namespace bodyspace::learn
