#include "learn/space_training.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>

#include "io/error.h"
#include "io/progress.h"
#include "io/space_map_format.h"

namespace bodyspace::learn {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

// The signals of one pass: training points in time order with the points interpolated along
// each movement segment; `breaks[k]` marks a signal that does not continue the previous one.
struct SignalSequence {
  std::vector<Eigen::Vector3d> signals;
  std::vector<char> breaks;
};

SignalSequence BuildSequence(const Points3& layer, const std::vector<int>& layer_index,
                             const std::vector<char>& held_out, const SpaceTrainingOptions& o) {
  SignalSequence seq;
  int previous = -1;  // position in `layer` of the previous training point
  for (int k = 0; k < static_cast<int>(layer.rows()); ++k) {
    if (held_out[k]) continue;
    const Eigen::Vector3d p = layer.row(k).transpose();
    bool continues = false;
    if (previous >= 0 && layer_index[k] == layer_index[previous] + 1) {
      // Successive samples of the log (nothing dropped between them) on one movement.
      const Eigen::Vector3d q = layer.row(previous).transpose();
      const double d = (p - q).norm();
      if (d <= o.max_segment) {
        continues = true;
        if (o.interpolation_step > 0.0) {
          const int pieces = static_cast<int>(std::floor(d / o.interpolation_step));
          for (int j = 1; j < pieces; ++j) {
            seq.signals.push_back(q + (p - q) * (static_cast<double>(j) / pieces));
            seq.breaks.push_back(0);
          }
        }
      }
    }
    seq.signals.push_back(p);
    seq.breaks.push_back(continues ? 0 : 1);
    previous = k;
  }
  return seq;
}

}  // namespace

const char* ToString(SignalOrder order) {
  switch (order) {
    case SignalOrder::kAuto:
      return "auto";
    case SignalOrder::kTimeOrder:
      return "time";
    case SignalOrder::kShuffled:
      return "shuffled";
  }
  return "unknown";
}

bool ParseSignalOrder(const std::string& text, SignalOrder* order) {
  for (SignalOrder o : {SignalOrder::kAuto, SignalOrder::kTimeOrder, SignalOrder::kShuffled}) {
    if (text == ToString(o)) {
      *order = o;
      return true;
    }
  }
  return false;
}

const char* ToString(SpaceTrainingStatus status) {
  switch (status) {
    case SpaceTrainingStatus::kNotRun:
      return "not run";
    case SpaceTrainingStatus::kSuccess:
      return "success";
    case SpaceTrainingStatus::kInvalidOptions:
      return "invalid options";
    case SpaceTrainingStatus::kNoData:
      return "no data";
  }
  return "unknown";
}

bool SpaceTrainingOptions::IsValid(std::string* error) const {
  std::ostringstream s;
  if (!gng.IsValid(error)) return false;
  if (!std::isfinite(max_height)) {
    s << "max_height = " << max_height << ": must be finite (m above the tray)";
  } else if (!(holdout_fraction >= 0.0 && holdout_fraction <= 0.5)) {
    s << "holdout_fraction = " << holdout_fraction << ": must lie in [0, 0.5]";
  } else if (holdout_block < 1) {
    s << "holdout_block = " << holdout_block << ": must be >= 1 sample";
  } else if (!(interpolation_step >= 0.0)) {
    s << "interpolation_step = " << interpolation_step << ": must be >= 0 m (0: off)";
  } else if (!(max_segment > 0.0)) {
    s << "max_segment = " << max_segment << ": must be > 0 m";
  } else if (min_signals < 0) {
    s << "min_signals = " << min_signals << ": must be >= 0";
  } else if (!(stationary_growth >= 0.0 && stationary_growth < 1.0)) {
    s << "stationary_growth = " << stationary_growth << ": must lie in [0, 1)";
  } else if (max_epochs < 1) {
    s << "max_epochs = " << max_epochs << ": must be >= 1";
  } else {
    for (std::int64_t t : snapshot_signals) {
      if (t < 1) {
        s << "snapshot_signals: " << t << " must be >= 1";
        break;
      }
    }
    if (s.tellp() == 0) return true;
  }
  if (error != nullptr) *error = s.str();
  return false;
}

SpaceTrainingSummary RunSpaceTraining(const SpaceTrainingOptions& options, const Points3& points,
                                      SpaceMap* map, std::vector<GrowthSnapshot>* growth) {
  const Clock::time_point start = Clock::now();
  SpaceTrainingSummary summary;
  summary.strategy = options.gng.strategy;
  summary.input_points = static_cast<int>(points.rows());
  std::string error;
  if (!options.IsValid(&error)) {
    summary.status = SpaceTrainingStatus::kInvalidOptions;
    summary.message = error;
    return summary;
  }
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    Require(points.row(i).allFinite(), "space training",
            "point " + std::to_string(i) + " is NaN or infinite");
  }

  // The layer above the tray, in time order; layer_index keeps each point's place in the log.
  std::vector<int> layer_index;
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    if (points(i, 2) <= options.max_height) layer_index.push_back(static_cast<int>(i));
  }
  const int n = static_cast<int>(layer_index.size());
  summary.layer_points = n;
  if (n < 2) {
    summary.status = SpaceTrainingStatus::kNoData;
    char buf[160];
    std::snprintf(buf, sizeof(buf),
                  "%d of %d points lie at most %.3f m above the tray; a map "
                  "needs at least 2",
                  n, summary.input_points, options.max_height);
    summary.message = buf;
    return summary;
  }
  Points3 layer(n, 3);
  for (int k = 0; k < n; ++k) layer.row(k) = points.row(layer_index[k]);

  // Held-out runs of successive samples, drawn with the seed.
  std::mt19937_64 rng(options.gng.seed ^ 0x9e3779b97f4a7c15ULL);
  std::vector<char> held_out(static_cast<size_t>(n), 0);
  {
    const int blocks = (n + options.holdout_block - 1) / options.holdout_block;
    int take = static_cast<int>(std::lround(options.holdout_fraction * blocks));
    // Training keeps at least one block.
    take = std::min(take, blocks - 1);
    std::vector<int> order(static_cast<size_t>(blocks));
    for (int b = 0; b < blocks; ++b) order[b] = b;
    for (int b = 0; b < take; ++b) {
      const int j = b + static_cast<int>(rng() % static_cast<std::uint64_t>(blocks - b));
      std::swap(order[b], order[j]);
      const int first = order[b] * options.holdout_block;
      const int last = std::min(n, first + options.holdout_block);
      for (int k = first; k < last; ++k) held_out[k] = 1;
    }
  }
  Points3 training(n, 3), holdout(n, 3);
  int nt = 0, nh = 0;
  for (int k = 0; k < n; ++k) {
    if (held_out[k]) {
      holdout.row(nh++) = layer.row(k);
    } else {
      training.row(nt++) = layer.row(k);
    }
  }
  training.conservativeResize(nt, 3);
  holdout.conservativeResize(nh, 3);
  summary.training_points = nt;
  summary.holdout_points = nh;

  const SignalSequence seq = BuildSequence(layer, layer_index, held_out, options);
  const auto per_epoch = static_cast<std::int64_t>(seq.signals.size());
  summary.signals_per_epoch = per_epoch;

  std::unique_ptr<GngLearner> learner = GngLearner::Create(options.gng);
  SignalOrder order = options.order;
  if (order == SignalOrder::kAuto) {
    order = options.gng.strategy == GngStrategy::kPaper ? SignalOrder::kTimeOrder
                                                        : SignalOrder::kShuffled;
  }
  summary.order = order;
  const std::int64_t required = std::max(options.min_signals, learner->MinimumSignals());

  std::vector<std::int64_t> snapshots = options.snapshot_signals;
  std::sort(snapshots.begin(), snapshots.end());
  size_t next_snapshot = 0;

  const Clock::time_point train_start = Clock::now();
  learner->Initialise(training);
  io::Progress progress("train-space " + std::string(ToString(options.gng.strategy)) + " passes",
                        options.max_epochs);
  std::vector<int> permutation(seq.signals.size());
  for (size_t k = 0; k < permutation.size(); ++k) permutation[k] = static_cast<int>(k);
  std::int64_t signals = 0;
  for (int epoch = 0; epoch < options.max_epochs; ++epoch) {
    const int before = learner->num_neurons();
    if (order == SignalOrder::kShuffled) {
      for (size_t k = permutation.size(); k > 1; --k) {
        std::swap(permutation[k - 1], permutation[rng() % k]);
      }
    }
    for (size_t k = 0; k < permutation.size(); ++k) {
      const int s = permutation[k];
      if (order == SignalOrder::kShuffled || seq.breaks[s]) learner->BreakSequence();
      learner->Present(seq.signals[s]);
      ++signals;
      while (next_snapshot < snapshots.size() && snapshots[next_snapshot] == signals) {
        if (growth != nullptr) growth->push_back({signals, learner->Snapshot()});
        ++next_snapshot;
      }
    }
    learner->BreakSequence();
    summary.epochs = epoch + 1;
    const int after = learner->num_neurons();
    summary.last_epoch_growth = static_cast<double>(after - before) / std::max(after, 1);
    if (options.show_progress) {
      progress.Update(epoch + 1, std::to_string(after) + " neurons");
    }
    if (signals >= required && summary.last_epoch_growth < options.stationary_growth) {
      summary.stationary = true;
      break;
    }
  }
  summary.training_time_s = Seconds(train_start);
  summary.signals = signals;
  summary.counters = learner->counters();
  summary.gng_parameters = learner->ResolvedParameters();
  *map = learner->Snapshot();
  if (options.show_progress) {
    // The bar counts passes up to max_epochs; a stationary map ends early.
    progress.Finish(std::to_string(summary.epochs) + " passes, " +
                    (summary.stationary ? "stationary, " : "") +
                    std::to_string(map->num_neurons()) + " neurons");
  }

  const Clock::time_point metrics_start = Clock::now();
  summary.training_metrics = ComputeSpaceMapMetrics(*map, training);
  summary.holdout_metrics = ComputeSpaceMapMetrics(*map, holdout);
  summary.metrics_time_s = Seconds(metrics_start);
  summary.status = SpaceTrainingStatus::kSuccess;
  summary.total_time_s = Seconds(start);
  return summary;
}

std::string SpaceTrainingSummary::BriefReport() const {
  if (!IsUsable()) return std::string("train-space: ") + ToString(status) + ": " + message;
  const SpaceMapMetrics& t = training_metrics;
  char buf[320];
  std::snprintf(buf, sizeof(buf),
                "train-space (%s): %d neurons, %d edges from %d points in %lld signals "
                "(%d passes) in %.3f s; QE %.1f mm, TE %.1f %%, coverage p95 %.1f mm",
                learn::ToString(strategy), t.neurons, t.edges, training_points,
                static_cast<long long>(signals), epochs, training_time_s,
                1e3 * t.quantisation_error, 100.0 * t.topographic_error,
                1e3 * holdout_metrics.coverage_p95);
  return buf;
}

std::string SpaceTrainingSummary::FullReport() const {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(4);
  s << "Space map training\n"
    << "  status                " << ToString(status) << (message.empty() ? "" : ": " + message)
    << "\n"
    << "  strategy              " << learn::ToString(strategy) << ", signals " << ToString(order)
    << "\n"
    << "  points                " << input_points << " given, " << layer_points << " in the layer, "
    << training_points << " training, " << holdout_points << " held out\n"
    << "  signals               " << signals << " (" << signals_per_epoch << " per pass, " << epochs
    << " passes, " << (stationary ? "stationary" : "stopped at max_epochs") << ", last pass grew "
    << 100.0 * last_epoch_growth << " %)\n"
    << "  strategy parameters   " << gng_parameters.dump() << "\n"
    << "  neurons grown         " << counters.insertions << ", removed " << counters.removed_neurons
    << "; edges removed " << counters.removed_edges << "\n";
  if (IsUsable()) {
    const SpaceMapMetrics& t = training_metrics;
    const SpaceMapMetrics& h = holdout_metrics;
    s << "  map                   " << t.neurons << " neurons, " << t.edges << " edges, "
      << t.components << " component(s), mean degree " << t.mean_degree << "\n"
      << "  median edge           " << 1e3 * t.median_edge_length << " mm, nearest neuron "
      << 1e3 * t.median_neighbour_spacing << " mm\n"
      << "  training points       QE " << 1e3 * t.quantisation_error << " mm, TE "
      << 100.0 * t.topographic_error << " %, p95 " << 1e3 * t.coverage_p95 << " mm\n"
      << "  held-out points       QE " << 1e3 * h.quantisation_error << " mm, TE "
      << 100.0 * h.topographic_error << " %, coverage p95 " << 1e3 * h.coverage_p95 << " mm, max "
      << 1e3 * h.max_distance << " mm\n";
  }
  s << "  time                  training " << training_time_s << " s, metrics " << metrics_time_s
    << " s, total " << total_time_s << " s\n";
  return s.str();
}

nlohmann::json SpaceTrainingSummary::MetricsJson() const {
  const SpaceMapMetrics& t = training_metrics;
  const SpaceMapMetrics& h = holdout_metrics;
  return {{"format", io::kSpaceMapFormat},
          {"strategy", learn::ToString(strategy)},
          {"neurons", t.neurons},
          {"edges", t.edges},
          {"components", t.components},
          {"mean_degree", t.mean_degree},
          {"median_edge_length_m", t.median_edge_length},
          {"median_neighbour_spacing_m", t.median_neighbour_spacing},
          {"quantisation_error_m", t.quantisation_error},
          {"topographic_error", t.topographic_error},
          {"coverage_p95_m", h.coverage_p95},
          {"holdout_quantisation_error_m", h.quantisation_error},
          {"holdout_topographic_error", h.topographic_error},
          {"holdout_max_distance_m", h.max_distance},
          {"input_points", input_points},
          {"layer_points", layer_points},
          {"training_points", training_points},
          {"holdout_points", holdout_points},
          {"signals", signals},
          {"passes", epochs},
          {"stationary", stationary},
          {"training_time_s", training_time_s},
          {"gng", gng_parameters}};
}

}  // namespace bodyspace::learn
