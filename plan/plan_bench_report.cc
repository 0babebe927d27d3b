#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <map>
#include <sstream>

#include "io/atomic_file.h"
#include "io/error.h"
#include "io/json_fields.h"
#include "io/plot.h"
#include "io/statistics.h"
#include "plan/plan_bench_internal.h"

// What `bodyspace bench plan` reports: the aggregates per kind and strategy from the runs,
// results.json, results.md and the box plots. A single run and a merge of shards write through
// the same code from the same runs, so their results agree to the last digit.
namespace bodyspace::plan {
namespace bench {
namespace {

using io::Median;
using io::Quantile;

// A share as "99.2 %", "-" when there is none.
std::string Percent(const nlohmann::json& share) {
  return share.is_number() ? Fixed(100.0 * share.get<double>(), 1) + " %" : std::string("-");
}

// A box plot: per group the box from the first to the third quartile, the median, whiskers to
// the extremes.
void BoxPlot(const std::vector<std::string>& labels, const std::vector<std::vector<double>>& groups,
             const io::FigureOptions& options, const std::string& path,
             std::optional<double> reference = std::nullopt) {
  io::Figure f(options);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& g : groups) {
    for (double v : g) lo = std::min(lo, v), hi = std::max(hi, v);
  }
  if (!std::isfinite(lo)) lo = 0.0, hi = 1.0;
  if (reference) lo = std::min(lo, *reference), hi = std::max(hi, *reference);
  const double pad = 0.08 * std::max(hi - lo, 1e-3);
  f.SetXRange(-0.5, static_cast<double>(groups.size()) - 0.5);
  f.SetYRange(lo - pad, hi + pad);
  for (std::size_t i = 0; i < groups.size(); ++i) {
    const io::Color c = io::PaletteColor(static_cast<int>(i));
    const double x = static_cast<double>(i);
    if (!groups[i].empty()) {
      const double q1 = Quantile(groups[i], 0.25), q2 = Quantile(groups[i], 0.5),
                   q3 = Quantile(groups[i], 0.75);
      const double mn = Quantile(groups[i], 0.0), mx = Quantile(groups[i], 1.0);
      f.AddRect(x - 0.25, q1, x + 0.25, std::max(q3, q1 + 1e-6), c, labels[i]);
      f.AddSegment(x - 0.25, q2, x + 0.25, q2, {0, 0, 0}, 3);
      f.AddSegment(x, mn, x, q1, {0, 0, 0}, 1);
      f.AddSegment(x, q3, x, mx, {0, 0, 0}, 1);
      f.AddSegment(x - 0.1, mn, x + 0.1, mn, {0, 0, 0}, 1);
      f.AddSegment(x - 0.1, mx, x + 0.1, mx, {0, 0, 0}, 1);
    }
    f.AddText(x - 0.3, lo - 0.6 * pad, labels[i] + " (" + std::to_string(groups[i].size()) + ")");
  }
  if (reference) f.AddHorizontalLine(*reference, {120, 120, 120}, "optimal");
  f.SavePng(path);
}

// The box plots' groups: per kind the verified makespans of every strategy that ran, per strategy
// the ratios to the proven optimum.
struct BoxGroups {
  std::map<std::string, std::vector<std::vector<double>>> makespans;
  std::map<std::string, std::vector<double>> ratios;
};

nlohmann::json Aggregates(const BenchRecord& record, BoxGroups* groups) {
  const bool detected = record.setup.value("scenes", std::string()) == "detected";
  auto& makespans = groups->makespans;
  auto& ratios = groups->ratios;
  nlohmann::json aggregates = nlohmann::json::object();
  for (const std::string& kname : record.kinds) {
    // Possible per seed: what the exact reference proved, else the best any planner did.
    std::map<unsigned, int> possible;
    for (const PlanBenchRun& r : record.runs) {
      if (r.kind != kname) continue;
      int& p = possible[r.seed];
      if (r.strategy == "exact" && r.proven && r.verified) {
        p = std::max(p, r.completed);
      } else if (r.verified) {
        p = std::max(p, r.completed);
      }
    }
    int possible_sum = 0;
    for (const auto& [seed, p] : possible) possible_sum += p;
    nlohmann::json per = nlohmann::json::object();
    std::map<std::string, std::map<unsigned, int>> completed_by;
    for (const char* name : kStrategies) {
      std::vector<double> ms, ratio, waits, plan_s, planner_s, clearance;
      std::vector<std::vector<double>> busy;
      int runs = 0, verified = 0, completed = 0, inserted = 0, relocations = 0, slowed = 0;
      int unsafe = 0, failed_grasps = 0, failed_releases = 0, refused_parts = 0, refused_holes = 0,
          inserted_true = 0, inserted_compared = 0, max_frames = 0, bounded = 0, within = 0,
          holes_bounded = 0, holes_within = 0;
      std::vector<double> cpu_per_frame_ms;
      for (const PlanBenchRun& r : record.runs) {
        if (r.kind != kname || r.strategy != name || !r.ran) continue;
        ++runs;
        unsafe += r.unsafe;
        failed_grasps += r.failed_grasps;
        failed_releases += r.failed_releases;
        refused_parts += r.refused_parts;
        refused_holes += r.refused_holes;
        max_frames = std::max(max_frames, r.frames);
        bounded += r.bounded;
        within += r.within_bound;
        holes_bounded += r.holes_bounded;
        holes_within += r.holes_within_bound;
        if (r.frames > 0) cpu_per_frame_ms.push_back(1e3 * r.perception_cpu / r.frames);
        if (r.inserted_true >= 0) {
          inserted_true += r.inserted_true;
          inserted_compared += r.verified ? r.inserted : 0;
        }
        completed_by[name][r.seed] = r.verified ? r.completed : 0;
        plan_s.push_back(r.planning_time);
        if (r.planner_time > 0.0) planner_s.push_back(r.planner_time);
        if (!r.verified) continue;
        ++verified;
        completed += r.completed;
        inserted += r.inserted;
        relocations += r.relocations;
        slowed += std::max(0, r.slowed_arm_arm);
        ms.push_back(r.makespan);
        waits.push_back(r.waits);
        if (r.ratio > 0.0) ratio.push_back(r.ratio);
        if (r.min_clearance > 0.0) clearance.push_back(r.min_clearance);
        busy.resize(std::max(busy.size(), r.busy_share.size()));
        for (std::size_t a = 0; a < r.busy_share.size(); ++a) busy[a].push_back(r.busy_share[a]);
      }
      if (runs == 0) continue;
      nlohmann::json busy_median = nlohmann::json::array();
      for (const auto& b : busy) busy_median.push_back(Median(b));
      per[name] = {
          {"runs", runs},
          {"verified", verified},
          {"completed", completed},
          {"possible", possible_sum},
          {"inserted", inserted},
          {"relocations", relocations},
          {"makespan_median_s", Median(ms)},
          {"ratio_median", Median(ratio)},
          {"ratio_count", ratio.size()},
          {"waits_median", Median(waits)},
          {"busy_share_median", busy_median},
          {"min_clearance_m",
           clearance.empty() ? 0.0 : *std::min_element(clearance.begin(), clearance.end())},
          {"planning_time_median_s", Median(plan_s)},
          {"planner_time_median_s", Median(planner_s)},
          {"planner_time_max_s",
           planner_s.empty() ? 0.0 : *std::max_element(planner_s.begin(), planner_s.end())},
          {"unsafe", unsafe},
          {"slowed_2x_arm_arm_violations", slowed},
          {"failed_grasps", failed_grasps},
          {"failed_releases", failed_releases},
          {"refused_parts", refused_parts},
          {"refused_holes", refused_holes},
          {"frames_max", max_frames},
          {"objects_within_stated_bound",
           bounded > 0 ? nlohmann::json(static_cast<double>(within) / bounded) : nlohmann::json()},
          {"objects_bounded", bounded},
          {"holes_within_stated_bound",
           holes_bounded > 0 ? nlohmann::json(static_cast<double>(holes_within) / holes_bounded)
                             : nlohmann::json()},
          {"holes_bounded", holes_bounded},
          {"perception_cpu_ms_per_frame_median", Median(cpu_per_frame_ms)},
          {"perception_cpu_ms_per_frame_max",
           cpu_per_frame_ms.empty()
               ? 0.0
               : *std::max_element(cpu_per_frame_ms.begin(), cpu_per_frame_ms.end())}};
      if (inserted_true > 0 || inserted_compared > 0) {
        per[name]["inserted_planning_on_truth"] = inserted_true;
        per[name]["inserted_over_truth"] =
            inserted_true > 0 ? static_cast<double>(inserted_compared) / inserted_true : 1.0;
      }
      makespans[kname].push_back(ms);
      ratios[name].insert(ratios[name].end(), ratio.begin(), ratio.end());
    }
    // Seeds on which `strategy` completed fewer stands than `other`.
    auto seeds_fewer = [&](const std::string& strategy, const std::string& other) {
      int below = 0;
      for (const auto& [seed, c] : completed_by[strategy]) {
        if (completed_by[other].count(seed) && c < completed_by[other][seed]) ++below;
      }
      return below;
    };
    // What the neural planner must achieve against the engineered baseline on this kind.
    if (per.contains("neural")) {
      nlohmann::json floors = nlohmann::json::object();
      auto seeds_below = [&](const std::string& other) { return seeds_fewer("neural", other); };
      floors["completes_as_many_as_engineered"] =
          per.contains("engineered") ? nlohmann::json(seeds_below("engineered") == 0)
                                     : nlohmann::json();
      floors["completes_as_many_as_exact"] =
          per.contains("exact") ? nlohmann::json(seeds_below("exact") == 0) : nlohmann::json();
      const double r = per["neural"]["ratio_median"].get<double>();
      floors["median_ratio_within_1.15"] =
          std::isfinite(r) ? nlohmann::json(r <= 1.15) : nlohmann::json();
      // Makespans compared on the seeds where both did as much (else the shorter one did less).
      std::vector<double> mn, me;
      for (const PlanBenchRun& n : record.runs) {
        if (n.kind != kname || n.strategy != "neural" || !n.verified) continue;
        for (const PlanBenchRun& e : record.runs) {
          if (e.kind == kname && e.seed == n.seed && e.strategy == "engineered" && e.verified &&
              e.inserted == n.inserted && e.completed == n.completed) {
            mn.push_back(n.makespan);
            me.push_back(e.makespan);
          }
        }
      }
      per["neural"]["seeds_comparable_with_engineered"] = mn.size();
      per["neural"]["makespan_median_on_comparable_s"] = Median(mn);
      if (per.contains("engineered"))
        per["engineered"]["makespan_median_on_comparable_s"] = Median(me);
      floors["median_makespan_not_above_engineered"] =
          mn.empty() ? nlohmann::json() : nlohmann::json(Median(mn) <= Median(me));
      if (detected) {
        const nlohmann::json& n = per["neural"];
        floors["no_unsafe_program"] = n["unsafe"].get<int>() == 0;
        floors["insertions_99pct_of_truth"] =
            n.contains("inserted_over_truth")
                ? nlohmann::json(n["inserted_over_truth"].get<double>() >= 0.99)
                : nlohmann::json();
        floors["at_most_5_frames"] = n["frames_max"].get<int>() <= 5;
        floors["perception_150ms_cpu_per_frame"] =
            n["perception_cpu_ms_per_frame_max"].get<double>() <= 150.0;
        floors["stated_bound_holds_for_99pct"] =
            n["objects_within_stated_bound"].is_number()
                ? nlohmann::json(n["objects_within_stated_bound"].get<double>() >= 0.99)
                : nlohmann::json();
      }
      per["floors"] = floors;
      per["neural"]["seeds_completing_fewer_than_engineered"] = seeds_below("engineered");
      per["neural"]["seeds_completing_fewer_than_exact"] = seeds_below("exact");
    }
    // What the learnt field must achieve against the default one on the same scenes.
    if (per.contains("learnt") && (per.contains("field") || per.contains("neural"))) {
      // The learnt field against the default one, both in the paper's assignment by field.
      const std::string base = per.contains("field") ? "field" : "neural";
      const int fewer = seeds_fewer("learnt", base);
      std::vector<double> paired;
      for (const PlanBenchRun& l : record.runs) {
        if (l.kind != kname || l.strategy != "learnt" || !l.verified) continue;
        for (const PlanBenchRun& n : record.runs) {
          if (n.kind == kname && n.seed == l.seed && n.strategy == base && n.verified &&
              n.makespan > 0.0)
            paired.push_back(l.makespan / n.makespan);
        }
      }
      nlohmann::json& l = per["learnt"];
      l["seeds_completing_fewer_than_default"] = fewer;
      l["makespan_over_default_median"] = Median(paired);
      l["makespan_median_over_default_median"] =
          l["makespan_median_s"].get<double>() / per[base]["makespan_median_s"].get<double>();
      nlohmann::json& floors = per["floors"];
      if (!floors.is_object()) floors = nlohmann::json::object();
      floors["learnt_completes_as_many_as_default"] = fewer == 0;
      if (kname == "scattered" || kname == "redundant") {
        floors["learnt_median_makespan_5pct_below_default"] =
            l["makespan_median_over_default_median"].get<double>() <= 0.95;
      }
    }
    // What the look-ahead must achieve against the paper's assignment by reward field.
    if (per.contains("neural") && per.contains("field")) {
      std::vector<double> own, paired;
      int proven = 0, fewer = 0, kept = 0;
      for (const PlanBenchRun& n : record.runs) {
        if (n.kind != kname || n.strategy != "neural" || !n.verified) continue;
        if (n.own_ratio > 0.0) {
          own.push_back(n.own_ratio);
          proven += n.own_proven;
        }
        kept += n.lookahead_kept;
        for (const PlanBenchRun& f : record.runs) {
          if (f.kind != kname || f.seed != n.seed || f.strategy != "field" || !f.verified) continue;
          fewer += n.completed < f.completed;
          if (f.makespan > 0.0) paired.push_back(n.makespan / f.makespan);
        }
      }
      nlohmann::json& n = per["neural"];
      n["own_ratio_median"] = Median(own);
      n["own_ratio_p90"] = own.empty() ? std::nan("") : Quantile(own, 0.9);
      n["own_ratio_count"] = own.size();
      n["own_optima_proven"] = proven;
      n["lookahead_kept"] = kept;
      n["seeds_completing_fewer_than_field"] = fewer;
      n["makespan_over_field_median"] = Median(paired);
      const double of_medians =
          n["makespan_median_s"].get<double>() / per["field"]["makespan_median_s"].get<double>();
      n["makespan_median_over_field_median"] = of_medians;
      nlohmann::json& floors = per["floors"];
      if (!floors.is_object()) floors = nlohmann::json::object();
      floors["lookahead_completes_as_many_as_field"] = fewer == 0;
      floors["lookahead_median_makespan_not_above_field"] =
          std::isfinite(of_medians) ? nlohmann::json(of_medians <= 1.0 + 1e-12) : nlohmann::json();
      if (kname == "scattered" || kname == "two-types") {
        floors["lookahead_median_makespan_8pct_below_field"] =
            std::isfinite(of_medians) ? nlohmann::json(of_medians <= 0.92) : nlohmann::json();
      }
      floors["own_ratio_median_within_1.03"] =
          own.empty() ? nlohmann::json() : nlohmann::json(Median(own) <= 1.03);
    }
    aggregates[kname] = per;
  }
  return aggregates;
}

}  // namespace

std::string Fixed(double x, int digits) {
  if (!std::isfinite(x)) return "-";
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << x;
  return s.str();
}

void WriteResults(const BenchRecord& record, bool figures, io::ArtifactWriter* writer,
                  PlanBenchSummary* summary) {
  BoxGroups box;
  auto& makespans = box.makespans;
  auto& ratios = box.ratios;
  summary->runs = record.runs;
  summary->aggregates = Aggregates(record, &box);
  summary->scaling = record.scaling;
  summary->wall_time = record.wall_time;
  const nlohmann::json& setup = record.setup;
  const std::string code_version = setup.value("code_version", std::string());
  const bool detected = setup.value("scenes", std::string()) == "detected";
  const std::string learnt_seen = setup.value("learnt_reward_seen_layouts", std::string());
  nlohmann::json runs = nlohmann::json::array();
  for (const PlanBenchRun& r : record.runs) runs.push_back(r.ToJson());
  nlohmann::json results = setup;
  results["format"] = "bodyspace.bench-plan/1";
  results["kinds"] = record.kinds;
  results["perception_failures"] = record.counts.perception_failures;
  results["unseen_objects"] = record.counts.unseen;
  results["phantom_detections"] = record.counts.phantoms;
  results["wall_time_s"] = record.wall_time;
  results["aggregates"] = summary->aggregates;
  results["scaling"] = record.scaling;
  results["runs"] = runs;
  io::WriteFileAtomic(writer->PathFor("results.json"), results.dump(2) + "\n");
  std::ostringstream md;
  md << "# bodyspace bench plan\n\n"
     << "Code " << code_version << ", " << setup.value("seeds", 0) << " seeds per kind (from "
     << setup.value("first_seed", 0u) << "), exact time limit "
     << setup.value("exact_time_limit_s", 0.0) << " s, " << Fixed(record.wall_time, 0)
     << " s in all.\n\n"
     << (detected
             ? "Every planner planned on the scene perceived from a simulated Kinect frame of the "
               "layout and was judged by the simulator on the true layout (" +
                   std::to_string(record.counts.perception_failures) + " perception failures, " +
                   std::to_string(record.counts.unseen) + " unseen objects, " +
                   std::to_string(record.counts.phantoms) +
                   " phantom detections over all layouts).\n\n"
             : std::string("Every planner planned on the true layout.\n\n"))
     << "completed / possible: stands completed (simulator) over the seeds / what the exact "
        "reference proved possible (else the best any planner did). makespan / optimal: only "
        "runs that did as much as the proven optimum (their count in brackets). The exact "
        "reference uses the engineered cell's motion-time model (KDL, static zones, mutex band, "
        "hand-over spot).\n"
     << (learnt_seen.empty() ? std::string() : "\n**Not unseen layouts:** " + learnt_seen + ".\n")
     << summary->FullReport();
  if (!record.scaling.empty()) {
    md << "\n### Planning time against layout size\n\nRandom layouts on the true scene, one "
          "thread; the planner's time for the accepted plan (verification apart).\n\n"
       << "| fuses | layouts | passed | inserted (look-ahead / field) | planning time look-ahead "
          "(s, median / max) | planning time field (s, median) | makespan look-ahead / field (s, "
          "median) |\n|---|---|---|---|---|---|---|\n";
    for (const nlohmann::json& row : record.scaling) {
      md << "| " << row["fuses"].get<int>() << " | " << row["layouts"].get<int>() << " | "
         << row["passed"].get<int>() << " | " << row["inserted"].get<int>() << " / "
         << row["field_inserted"].get<int>() << " | "
         << Fixed(row["planning_time_median_s"].get<double>(), 3) << " / "
         << Fixed(row["planning_time_max_s"].get<double>(), 3) << " | "
         << Fixed(row["field_planning_time_median_s"].get<double>(), 3) << " | "
         << Fixed(row["makespan_median_s"].get<double>(), 1) << " / "
         << Fixed(row["field_makespan_median_s"].get<double>(), 1) << " |\n";
    }
  }
  io::WriteFileAtomic(writer->PathFor("results.md"), md.str());
  if (figures) {
    std::filesystem::create_directories(writer->PathFor("figures"));
    for (const auto& [kname, groups] : makespans) {
      std::vector<std::string> labels;
      for (const char* name : kStrategies) {
        if (summary->aggregates[kname].contains(name)) labels.push_back(name);
      }
      io::FigureOptions fo;
      fo.title = "makespan, " + kname;
      fo.y_label = "makespan (s)";
      BoxPlot(labels, groups, fo, writer->PathFor("figures/makespan_" + kname + ".png").string());
    }
    std::vector<std::string> labels;
    std::vector<std::vector<double>> groups;
    for (const char* name : {"neural", "learnt", "engineered"}) {
      if (ratios.count(name)) labels.push_back(name), groups.push_back(ratios[name]);
    }
    io::FigureOptions fo;
    fo.title = "makespan / proven optimum, all kinds";
    fo.y_label = "ratio";
    BoxPlot(labels, groups, fo, writer->PathFor("figures/ratio.png").string(), 1.0);
  }
}

}  // namespace bench

namespace {
using bench::Fixed;
using bench::kStrategies;
using bench::Percent;
}  // namespace

std::string PlanBenchSummary::BriefReport() const {
  std::ostringstream s;
  s.precision(3);
  s << "bench plan: " << runs.size() << " runs in " << wall_time << " s";
  if (!message.empty()) s << "; " << message;
  return s.str();
}

std::string PlanBenchSummary::FullReport() const {
  std::ostringstream s;
  for (const auto& [kind, per] : aggregates.items()) {
    s << "\n### " << kind << "\n\n";
    s << "| planner | completed / possible | inserted | makespan (s, median) | makespan / optimal "
         "(median) | waits (median) | relocations | busy share per arm (median) | min clearance "
         "(mm) | planning time (s, median) | verdict | unsafe (failed grasps / releases) | "
         "refused parts / holes | "
         "inserted vs on the truth | frames | perception CPU per frame (ms, median / max) | "
         "within the stated 99 % bound (objects / holes) |\n";
    s << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const char* name : kStrategies) {
      if (!per.contains(name)) continue;
      const nlohmann::json& a = per[name];
      std::string busy;
      for (const auto& b : a["busy_share_median"]) {
        busy += (busy.empty() ? "" : " / ") + Fixed(b.get<double>());
      }
      s << "| " << name << " | " << a["completed"].get<int>() << " / " << a["possible"].get<int>()
        << " | " << a["inserted"].get<int>() << " | " << Fixed(a["makespan_median_s"].get<double>())
        << " | " << Fixed(a["ratio_median"].get<double>(), 3) << " (" << a["ratio_count"].get<int>()
        << ") | " << Fixed(a["waits_median"].get<double>(), 1) << " | "
        << a["relocations"].get<int>() << " | " << (busy.empty() ? "-" : busy) << " | "
        << Fixed(a["min_clearance_m"].get<double>() * 1e3, 1) << " | "
        << Fixed(a["planning_time_median_s"].get<double>(), 3) << " | " << a["verified"].get<int>()
        << "/" << a["runs"].get<int>() << " passed | " << a["unsafe"].get<int>() << " ("
        << a["failed_grasps"].get<int>() << " / " << a["failed_releases"].get<int>() << ") | "
        << a["refused_parts"].get<int>() << " / " << a["refused_holes"].get<int>() << " | "
        << (a.contains("inserted_planning_on_truth")
                ? std::to_string(a["inserted"].get<int>()) + " / " +
                      std::to_string(a["inserted_planning_on_truth"].get<int>()) + " (" +
                      Fixed(100.0 * a["inserted_over_truth"].get<double>(), 1) + " %)"
                : std::string("-"))
        << " | " << a["frames_max"].get<int>() << " | "
        << Fixed(a["perception_cpu_ms_per_frame_median"].get<double>(), 0) << " / "
        << Fixed(a["perception_cpu_ms_per_frame_max"].get<double>(), 0) << " | "
        << Percent(a["objects_within_stated_bound"]) << " / "
        << Percent(a["holes_within_stated_bound"]) << " |\n";
    }
    if (per.contains("floors")) {
      if (per.contains("neural") && per["neural"].contains("seeds_comparable_with_engineered")) {
        const nlohmann::json& n = per["neural"];
        s << "\nNeural completes fewer stands than engineered on "
          << n["seeds_completing_fewer_than_engineered"].get<int>()
          << " seeds and fewer than exact on " << n["seeds_completing_fewer_than_exact"].get<int>()
          << "; on the " << n["seeds_comparable_with_engineered"].get<int>()
          << " seeds where both did as much, median makespan neural "
          << Fixed(n["makespan_median_on_comparable_s"].get<double>()) << " s vs engineered "
          << Fixed(per["engineered"]["makespan_median_on_comparable_s"].get<double>()) << " s.\n";
      }
      if (per.contains("learnt") && per["learnt"].contains("makespan_over_default_median")) {
        const nlohmann::json& l = per["learnt"];
        s << "\nLearnt reward field vs default: median makespan "
          << Fixed(l["makespan_median_s"].get<double>()) << " s vs "
          << Fixed(
                 per[per.contains("field") ? "field" : "neural"]["makespan_median_s"].get<double>())
          << " s (ratio of medians "
          << Fixed(l["makespan_median_over_default_median"].get<double>(), 3)
          << ", median of per-layout ratios "
          << Fixed(l["makespan_over_default_median"].get<double>(), 3) << "); fewer stands on "
          << l["seeds_completing_fewer_than_default"].get<int>() << " layouts.\n";
      }
      if (per.contains("field") && per["neural"].contains("makespan_median_over_field_median")) {
        const nlohmann::json& n = per["neural"];
        s << "\nLook-ahead vs the reward field's assignment: median makespan "
          << Fixed(n["makespan_median_s"].get<double>()) << " s vs "
          << Fixed(per["field"]["makespan_median_s"].get<double>()) << " s (ratio of medians "
          << Fixed(n["makespan_median_over_field_median"].get<double>(), 3)
          << ", median of per-layout ratios "
          << Fixed(n["makespan_over_field_median"].get<double>(), 3) << "); fewer stands on "
          << n["seeds_completing_fewer_than_field"].get<int>()
          << " layouts; the look-ahead's plan kept on " << n["lookahead_kept"].get<int>()
          << ". Makespan / own optimum (the model's): median "
          << Fixed(n["own_ratio_median"].get<double>(), 3) << ", p90 "
          << Fixed(n["own_ratio_p90"].get<double>(), 3) << " over "
          << n["own_ratio_count"].get<int>() << " layouts, " << n["own_optima_proven"].get<int>()
          << " optima proven.\n";
      }
      s << "\nFloors: ";
      for (const auto& [floor, ok] : per["floors"].items()) {
        s << floor << " " << (ok.is_null() ? "n/a" : ok.get<bool>() ? "met" : "MISSED") << "; ";
      }
      s << "\n";
    }
  }
  return s.str();
}

}  // namespace bodyspace::plan
