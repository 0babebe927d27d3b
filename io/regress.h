#pragma once

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace bodyspace::io {

// Regression checks over the whole pipeline: a pinned pipeline of stage commands runs
// on pinned seeds, the metrics of what it writes are compared with a baseline file's values and
// tolerances, and what moved is reported as a table.
//
// The runner executes the stage executables (as the front does) and reads only what they write
// (manifests, reports, scene files), so it sits in io/ and needs no stage's library.

inline constexpr const char* kBaselineFormat = "bodyspace.regress-baseline/1";

// One pipeline step: `bodyspace <stage> <args>`, with "{out}" in args replaced by the run
// directory. `artifact` (relative to the run directory) is what the step writes: an artifact
// directory (its manifest metrics, and report.json when there is one, are collected) or a scene
// file (object counts are collected). `truth` names the ground-truth scene of a detected one.
struct RegressStep {
  std::string name;  // metric prefix, e.g. "train-body/tx90l"
  std::string stage;
  std::vector<std::string> args;
  std::string artifact;
  std::string truth;
  // Exit statuses that are outcomes to compare rather than failures to run: the simulator
  // exits 3 on an unsafe or wrong program, and that verdict belongs in the table.
  std::vector<int> accepted_status = {0};
};

struct RegressProfile {
  std::string name;  // "quick" or "full"
  std::vector<RegressStep> steps;
};

// The pinned pipeline: for every arm of the reference cell a babbling log for its space map and
// a smaller one for its body model, train-body and train-space; a scene of every kind, render
// + perceive of the scattered one; plan and sim on the detected scattered scene and on the
// cooperation scene (`quick`, sized for CI: a few minutes on 2 cores) or on every kind too
// (`full`, for `make regress`).
RegressProfile PinnedProfile(const std::string& name);

// A compared value. Numbers pass when |now - baseline| <= max(abs, rel * |baseline|) (only the
// fall counts for a `floor`); strings (verdicts) and digests must be equal.
struct BaselineEntry {
  nlohmann::json value;
  double abs = 0.0;
  double rel = 0.0;
  // A digest that differs is reported but fails only with `strict_digests`: learnt models
  // differ in the last bits between CPUs with and without FMA / AVX-512, and a plan built on
  // them may differ in a trajectory sample without being worse.
  bool digest = false;
  // A clearance: a plan that keeps the arms further apart is not worse, so only a fall beyond
  // the tolerance fails. (Another build's rounding may pick another schedule of the same
  // insertions: the full profile's redundant plan keeps 69 mm natively and 195 mm in the
  // portable build.)
  bool floor = false;
  // The work a solver did to get there (LM evaluations, schedules searched, PMP reaches): it
  // follows the CPU's rounding and says nothing of the result, which its own entries check;
  // reported, failed only with `strict_digests`, like a digest.
  bool effort = false;
};

// The tolerance `--update` gives a new metric: exact for what the cell achieves (assemblies,
// parts inserted, insertions, relocations; verdicts and statuses), for seeded generation
// (scenes, babbling) and for detection counts; loose for learnt models (training RMSE +-50 %,
// map sizes +-5 %, map quality +-25 %) and what is planned on them (makespans, clearances
// +-25 %), which another CPU (FMA, AVX-512) or library build moves; clearances may only fall
// within it (BaselineEntry::floor); program digests and solver effort are reported, not failed
// (BaselineEntry::digest, BaselineEntry::effort).
BaselineEntry DefaultEntry(const std::string& key, const nlohmann::json& value);

struct Baseline {
  std::string profile;
  std::map<std::string, BaselineEntry> entries;
};

Baseline ReadBaseline(const std::string& path);
void WriteBaseline(const std::string& path, const Baseline& baseline);  // atomic

struct RegressOptions {
  std::string profile = "quick";
  std::filesystem::path baseline;
  std::filesystem::path work_dir;  // where the pipeline writes (kept for inspection)
  std::filesystem::path bin_dir;   // where bodyspace-<stage> executables are
  bool update = false;             // rewrite the baseline from this run
  bool strict_digests = false;
  bool IsValid(std::string* error) const;
};

struct RegressRow {
  std::string key;
  std::string baseline;
  std::string now;
  std::string change;  // "+3.2 %", "changed", "missing", "new"
  std::string tolerance;
  bool failed = false;
};

struct RegressSummary {
  std::vector<RegressRow> rows;  // every compared entry, failed ones first
  int failed = 0;
  int compared = 0;
  int steps_run = 0;
  double seconds = 0.0;
  bool updated = false;
  std::string BriefReport() const;
  std::string FullReport() const;  // the table
  bool Ok() const { return failed == 0; }
};

// Every numeric, string or digest metric a run produced, flattened to "step/metric.path".
// Timings (keys naming time, seconds, per-epoch, eta, elapsed) are left out: machines differ.
std::map<std::string, nlohmann::json> CollectMetrics(const RegressProfile& profile,
                                                     const std::filesystem::path& run_dir);

// Compares collected metrics with a baseline into `summary` (rows, failed, compared); metrics
// the baseline does not list are added as "new" rows when `report_new`.
void Compare(const Baseline& baseline, const std::map<std::string, nlohmann::json>& now,
             bool strict_digests, bool report_new, RegressSummary* summary);

// Runs the profile, then compares with (or, with `update`, rewrites) the baseline.
RegressSummary RunRegress(const RegressOptions& options);

}  // namespace bodyspace::io
