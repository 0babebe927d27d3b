#include "plan/learn_reward_stage.h"

#include <algorithm>
#include <filesystem>
#include <memory>

#include "io/atomic_file.h"
#include "io/catalogue.h"
#include "io/error.h"
#include "io/manifest.h"
#include "io/reward_field_format.h"
#include "learn/space_figures.h"

namespace bodyspace::plan {
namespace {

double Mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? NAN : s / static_cast<double>(v.size());
}

}  // namespace

bool LearnRewardStageOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (models_dir.empty()) return fail("models_dir: a models directory is required");
  if (curve_window < 0) return fail("curve_window: must be >= 0");
  std::string nested;
  if (!learning.IsValid(&nested)) return fail(nested);
  return true;
}

io::Figure LearningCurve(const RewardLearningResult& result, int window) {
  io::FigureOptions fo;
  fo.title = "reward learning: makespan per " + std::to_string(window) + " episodes";
  fo.x_label = "episode";
  fo.y_label = "mean makespan (s)";
  io::Figure f(fo);
  std::vector<double> x, d, l;
  for (std::size_t k = 0; k < result.episodes.size(); k += window) {
    std::vector<double> wd, wl;
    for (std::size_t j = k; j < std::min(result.episodes.size(), k + window); ++j) {
      const RewardEpisode& e = result.episodes[j];
      if (e.default_makespan > 0.0 && e.learnt_makespan > 0.0) {
        wd.push_back(e.default_makespan);
        wl.push_back(e.learnt_makespan);
      }
    }
    if (wd.empty()) continue;
    x.push_back(static_cast<double>(k) + 0.5 * static_cast<double>(window));
    d.push_back(Mean(wd));
    l.push_back(Mean(wl));
  }
  if (x.size() == 1) {  // a line needs two points
    x.push_back(x[0] + 1e-3);
    d.push_back(d[0]);
    l.push_back(l[0]);
  }
  f.AddLine(x, d, io::PaletteColor(0), "default field", 2);
  f.AddLine(x, l, io::PaletteColor(1), "learnt field (before the episode's update)", 2);
  return f;
}

RewardLearningResult RunLearnRewardStage(const LearnRewardStageOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw Error("invalid options: " + error);
  const std::string cell_path =
      options.cell_path.empty() ? io::ReferenceCellPath() : options.cell_path;
  const hw::Cell cell = hw::Cell::Load(cell_path);
  const std::vector<ArmModels> models = LoadArmModels(cell, options.models_dir);
  const std::filesystem::path out = options.out_dir.empty()
                                        ? std::filesystem::path(options.models_dir)
                                        : std::filesystem::path(options.out_dir);
  // Claim every destination before the episodes, so an existing artifact fails fast.
  std::vector<std::unique_ptr<io::ArtifactWriter>> writers;
  for (const hw::Arm& arm : cell.arms()) {
    std::filesystem::create_directories(out / arm.name());
    writers.push_back(std::make_unique<io::ArtifactWriter>(
        out / arm.name() / "reward", io::kRewardFieldKind, options.overwrite));
  }
  RewardLearningResult result = LearnRewardFields(cell, models, options.learning);
  if (result.status != RewardLearningStatus::kSuccess) {
    throw Error("learn-reward: " + result.message);
  }

  const RewardLearningOptions& lo = options.learning;
  nlohmann::json kinds = nlohmann::json::array();
  for (datasets::LayoutKind k : lo.kinds) kinds.push_back(datasets::ToString(k));
  unsigned last_seed = 0;
  for (const RewardEpisode& e : result.episodes) last_seed = std::max(last_seed, e.seed);
  nlohmann::json episodes = nlohmann::json::array();
  for (const RewardEpisode& e : result.episodes) episodes.push_back(e.ToJson());
  const nlohmann::json learning_options = {{"episodes", lo.episodes},
                                           {"kinds", kinds},
                                           {"first_seed", lo.first_seed},
                                           {"layouts", lo.layouts},
                                           {"seed", lo.learning.seed},
                                           {"exploration", lo.learning.exploration},
                                           {"learning_rate", lo.learning.learning_rate},
                                           {"smoothing", lo.learning.smoothing},
                                           {"max_log_change", lo.learning.max_log_change},
                                           {"floor", lo.learning.floor},
                                           {"assembly_price_s", lo.assembly_price},
                                           {"insertion_price_s", lo.insertion_price},
                                           {"failure_price_s", lo.failure_price}};
  const double recent = result.RecentMakespanRatio(std::max(1, lo.episodes / 5));
  std::unique_ptr<io::Figure> curve;
  const int window =
      options.curve_window > 0 ? options.curve_window : std::max(1, lo.episodes / 20);
  if (options.figures) curve = std::make_unique<io::Figure>(LearningCurve(result, window));
  for (std::size_t a = 0; a < cell.arms().size(); ++a) {
    const hw::Arm& arm = cell.arms()[a];
    io::ArtifactWriter& w = *writers[a];
    io::WriteRewardFieldFiles(w.PathFor(""), result.fields[a].values());
    io::WriteFileAtomic(w.PathFor("learning.json"),
                        nlohmann::json({{"format", "bodyspace.reward-learning/1"},
                                        {"arm", arm.name()},
                                        {"options", learning_options},
                                        {"episodes", episodes}})
                                .dump(1) +
                            "\n");
    if (options.figures) {
      std::filesystem::create_directories(w.PathFor("figures"));
      curve->SavePng(w.PathFor("figures/learning_curve.png").string());
      learn::SaveRewardFieldsPng(
          models[a].map, {{"default", result.defaults[a]}, {"learnt", result.fields[a]}},
          "reward field of " + arm.name(), w.PathFor("figures/fields.png").string());
    }
    const std::filesystem::path arm_dir = std::filesystem::path(options.models_dir) / arm.name();
    w.AddInput("cell", cell_path);
    w.AddInput("space", arm_dir / "space");
    w.AddInput("body", arm_dir / "body");
    io::Manifest& m = w.manifest();
    m.producer.options = learning_options;
    m.metrics = {{"format", io::kRewardFieldFormat},
                 {"arm", arm.name()},
                 {"neurons", result.fields[a].size()},
                 {"space_map_manifest_sha256", io::ArtifactManifestSha256(arm_dir / "space")},
                 {"episodes", result.episodes.size()},
                 {"layout_seeds", {lo.first_seed, last_seed}},
                 {"recent_makespan_ratio", recent},
                 {"wall_time_s", result.wall_time}};
  }
  for (auto& w : writers) w->Commit();
  return result;
}

}  // namespace bodyspace::plan
