#include "plan/reward_learning.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <map>
#include <sstream>

#include "datasets/scene_generator.h"
#include "io/error.h"
#include "io/progress.h"
#include "io/statistics.h"

namespace bodyspace::plan {
namespace {

using io::Median;

// The places an arm could act on in a layout: every part's grasp point and every hole's
// insertion point (the neurons whose reward ranks the arm's choices).
learn::Points3 PlacesOf(const hw::Cell& cell, const io::Scene& scene) {
  std::vector<Eigen::Vector3d> places;
  const io::Catalogue& catalogue = cell.catalogue();
  for (const io::SceneObject& o : scene.objects) {
    const io::ObjectKind& kind = catalogue.Get(o.kind);
    if (!kind.IsStand()) {
      places.push_back(datasets::GraspPoint(o, kind));
      continue;
    }
    // Every stand accepts a kind of the catalogue (the cell reader checks).
    const io::ObjectKind& part = catalogue.Get(kind.accepts);
    for (const io::HoleInWorld& h : io::HolesOf(o, kind))
      places.push_back(datasets::InsertionPoint(h, part));
  }
  learn::Points3 p(static_cast<Eigen::Index>(places.size()), 3);
  for (std::size_t k = 0; k < places.size(); ++k) p.row(static_cast<Eigen::Index>(k)) = places[k];
  return p;
}

}  // namespace

bool RewardLearningOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (kinds.empty()) return fail("kinds: at least one layout kind");
  for (datasets::LayoutKind k : kinds) {
    if (k == datasets::LayoutKind::kRandom) return fail("kinds: 'random' needs counts");
  }
  if (episodes < 1) return fail("episodes: must be >= 1, got " + std::to_string(episodes));
  if (!(assembly_price >= 0.0 && insertion_price >= 0.0 && failure_price >= 0.0))
    return fail("prices: must be >= 0");
  std::string nested;
  if (!learning.IsValid(&nested)) return fail("learning." + nested);
  if (layouts < 0) return fail("layouts: must be >= 0");
  if (!default_field.IsValid(&nested)) return fail("default_field." + nested);
  if (!planning.IsValid(&nested)) return fail("planning." + nested);
  return true;
}

nlohmann::json RewardEpisode::ToJson() const {
  return {{"episode", index},
          {"kind", kind},
          {"seed", seed},
          {"default_makespan_s", default_makespan},
          {"learnt_makespan_s", learnt_makespan},
          {"default_assemblies", default_assemblies},
          {"learnt_assemblies", learnt_assemblies},
          {"default_cost_s", default_cost},
          {"learnt_cost_s", learnt_cost},
          {"plus_cost_s", plus_cost},
          {"minus_cost_s", minus_cost},
          {"advantage", advantage}};
}

double EpisodeCost(const VerifiedPlan& plan, const RewardLearningOptions& options) {
  if (!plan.verified) return options.failure_price;
  const io::SimReport& r = plan.verification.report;
  return r.makespan - options.assembly_price * r.assemblies_completed -
         options.insertion_price * r.parts_inserted;
}

double RewardLearningResult::RecentMakespanRatio(int window) const {
  std::vector<double> ratios;
  const int from = std::max(0, static_cast<int>(episodes.size()) - window);
  for (int k = from; k < static_cast<int>(episodes.size()); ++k) {
    const RewardEpisode& e = episodes[k];
    if (e.default_makespan > 0.0 && e.learnt_makespan > 0.0)
      ratios.push_back(e.learnt_makespan / e.default_makespan);
  }
  return Median(ratios);
}

std::string RewardLearningResult::BriefReport() const {
  std::ostringstream s;
  s << std::setprecision(3);
  s << "learn-reward: " << episodes.size() << " episodes in " << wall_time << " s";
  if (!message.empty()) s << "; " << message;
  if (!episodes.empty()) {
    const int window = std::max(1, static_cast<int>(episodes.size()) / 5);
    s << "; learnt / default makespan over the last " << window << " episodes (median) "
      << RecentMakespanRatio(window);
  }
  return s.str();
}

std::string RewardLearningResult::FullReport() const {
  std::ostringstream s;
  s << BriefReport() << "\n";
  const int window = std::max(1, static_cast<int>(episodes.size()) / 10);
  s << std::fixed << std::setprecision(3);
  for (std::size_t k = 0; k < episodes.size(); k += window) {
    std::vector<double> r;
    int lost = 0;
    for (std::size_t j = k; j < std::min(episodes.size(), k + window); ++j) {
      const RewardEpisode& e = episodes[j];
      if (e.default_makespan > 0.0 && e.learnt_makespan > 0.0)
        r.push_back(e.learnt_makespan / e.default_makespan);
      lost += std::max(0, e.default_assemblies - e.learnt_assemblies);
    }
    s << "  episodes " << k << "-" << std::min(episodes.size(), k + window) - 1
      << ": learnt / default makespan " << Median(r) << ", assemblies lost " << lost << "\n";
  }
  return s.str();
}

RewardLearningResult LearnRewardFields(const hw::Cell& cell, const std::vector<ArmModels>& models,
                                       const RewardLearningOptions& options) {
  const auto start_time = std::chrono::steady_clock::now();
  RewardLearningResult result;
  std::string error;
  if (!options.IsValid(&error)) {
    result.status = RewardLearningStatus::kInvalidOptions;
    result.message = error;
    return result;
  }
  Require(models.size() == cell.arms().size(), "LearnRewardFields",
          "one ArmModels per arm of the cell");
  // Four copies of the models whose reward fields are swapped per run; a PlanningSpace keeps a
  // reference to its models, so each copy gets its own.
  enum Run { kDefault, kLearnt, kPlus, kMinus, kRuns };
  std::vector<std::vector<ArmModels>> copies(kRuns, models);
  std::vector<std::unique_ptr<PlanningSpace>> spaces;
  for (auto& c : copies) spaces.push_back(std::make_unique<PlanningSpace>(cell, c));
  std::vector<learn::RewardLearner> learners;
  const learn::ActivityField activity(options.planning.planner.activity);
  for (std::size_t a = 0; a < models.size(); ++a) {
    learn::RewardLearningOptions lo = options.learning;
    lo.seed = options.learning.seed * 7919u + static_cast<unsigned>(a);  // an independent stream
    learners.emplace_back(models[a].map, models[a].reward, lo);
    result.start.push_back(models[a].reward);
    copies[kDefault][a].reward = learn::RewardField::Default(
        models[a].map, cell.arms()[a].world_from_base.translation().y(), options.default_field);
    result.defaults.push_back(copies[kDefault][a].reward);
  }
  // The default field's outcome per layout, for layouts that come round again.
  struct Outcome {
    double cost = 0.0, makespan = 0.0;
    int assemblies = 0;
  };
  std::map<unsigned, Outcome> default_outcomes;

  io::Progress progress("learn-reward", options.episodes);
  for (int e = 0; e < options.episodes; ++e) {
    RewardEpisode episode;
    episode.index = e;
    const int layout_index = options.layouts > 0 ? e % options.layouts : e;
    const datasets::LayoutKind kind = options.kinds[layout_index % options.kinds.size()];
    episode.kind = datasets::ToString(kind);
    // Layouts that cannot be generated are skipped, their seed with them.
    io::Scene scene;
    datasets::SceneSummary layout;
    for (unsigned attempt = 0; attempt < 20; ++attempt) {
      datasets::SceneOptions so;
      so.kind = kind;
      so.seed = options.first_seed + static_cast<unsigned>(layout_index) + attempt * 1000003u;
      layout = datasets::GenerateScene(cell, so, &scene);
      episode.seed = so.seed;
      if (layout.success) break;
    }
    if (!layout.success)
      throw Error("learn-reward: no " + episode.kind + " layout: " + layout.message);
    std::vector<Eigen::VectorXd> involvement;
    const learn::Points3 places = PlacesOf(cell, scene);
    for (std::size_t a = 0; a < models.size(); ++a) {
      involvement.push_back(learn::RewardLearner::InvolvementAt(models[a].map, activity, places));
      copies[kLearnt][a].reward = learners[a].field();
      auto [plus, minus] = learners[a].Explore();
      copies[kPlus][a].reward = std::move(plus);
      copies[kMinus][a].reward = std::move(minus);
    }
    Outcome outcome[kRuns];
    for (int r = 0; r < kRuns; ++r) {
      if (r == kDefault && default_outcomes.count(episode.seed)) {
        outcome[r] = default_outcomes[episode.seed];
        continue;
      }
      const VerifiedPlan v = PlanAndVerify(*spaces[r], scene, options.planning);
      outcome[r].cost = EpisodeCost(v, options);
      outcome[r].makespan = v.verified ? v.verification.report.makespan : 0.0;
      outcome[r].assemblies = v.verified ? v.verification.report.assemblies_completed : 0;
      if (r == kDefault) default_outcomes[episode.seed] = outcome[r];
    }
    episode.default_makespan = outcome[kDefault].makespan;
    episode.learnt_makespan = outcome[kLearnt].makespan;
    episode.default_assemblies = outcome[kDefault].assemblies;
    episode.learnt_assemblies = outcome[kLearnt].assemblies;
    episode.default_cost = outcome[kDefault].cost;
    episode.learnt_cost = outcome[kLearnt].cost;
    episode.plus_cost = outcome[kPlus].cost;
    episode.minus_cost = outcome[kMinus].cost;
    // Relative to the learnt field's makespan on this layout, so short and long layouts weigh
    // alike; clipped, so one probe that lost an assembly does not throw the field across the map.
    const double scale = std::max(episode.learnt_makespan, 1.0);
    episode.advantage = std::clamp((episode.minus_cost - episode.plus_cost) / scale, -1.0, 1.0);
    for (std::size_t a = 0; a < models.size(); ++a)
      learners[a].Learn(episode.advantage, involvement[a]);
    result.episodes.push_back(episode);
    if (options.show_progress) {
      std::ostringstream note;
      note << episode.kind << ", learnt / default (recent) " << std::setprecision(3)
           << result.RecentMakespanRatio(25);
      progress.Update(e + 1, note.str());
    }
  }
  if (options.show_progress) progress.Finish();
  for (const learn::RewardLearner& l : learners) result.fields.push_back(l.field());
  result.status = RewardLearningStatus::kSuccess;
  result.wall_time =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
  return result;
}

}  // namespace bodyspace::plan
