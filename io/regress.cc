#include "io/regress.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <regex>
#include <sstream>
#include <utility>

#include "io/atomic_file.h"
#include "io/catalogue.h"
#include "io/cell.h"
#include "io/error.h"
#include "io/json_fields.h"
#include "io/json_flatten.h"
#include "io/progress.h"
#include "io/scene.h"
#include "io/sha256.h"
#include "io/stable_sort.h"
#include "io/staging.h"

namespace bodyspace::io {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Marks a directory RunRegress made, which the next run may replace.
constexpr const char* kWorkMarker = ".bodyspace-regress";

// Machine-dependent numbers are not regressions.
bool IsTiming(const std::string& key) {
  static const std::regex timing(
      "(time|seconds|elapsed|wall|cpu|per_epoch|_eta|train_s|planning_s|total_s|rays_s|_ms_per|"
      "per_frame_ms|"
      "registered|created|code_version)",
      std::regex::icase);
  if (key.find("makespan") != std::string::npos) return false;  // planned, not measured
  return std::regex_search(key, timing);
}

// The last component of a flattened key ("a.b[2].c" -> "c").
std::string LastComponent(const std::string& key) {
  const std::size_t at = key.find_last_of(".]/");
  return at == std::string::npos ? key : key.substr(at + 1);
}

// The comparable leaves of `j` under `prefix`: numbers, strings and booleans that are not
// timings; long arrays (curves and histories) are left out, their summaries are compared.
// A report's one-line messages (they print numbers already compared on their own) and, with
// `scalars_only`, its per-item lists (sub-tasks, attempts, steps, violations: their count moves
// when one item does, and the report's totals say what matters) are left out too.
void AddComparable(const json& j, const std::string& prefix, bool scalars_only,
                   std::map<std::string, json>* out) {
  for (auto& [key, leaf] : FlattenJson(j, prefix)) {
    if (!(leaf.is_number() || leaf.is_string() || leaf.is_boolean()) || IsTiming(key)) continue;
    if (scalars_only) {
      const std::string rest = key.substr(prefix.size());
      const std::string last = LastComponent(key);
      if (rest.find('[') != std::string::npos || rest.rfind(".options.", 0) == 0 ||
          last == "message" || last == "reason") {
        continue;
      }
    }
    (*out)[key] = std::move(leaf);
  }
}

double Median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Detections matched to the truth greedily by distance (within 10 mm, the perception floors'
// radius): counts, kind agreement and position errors.
void SceneMetrics(const Scene& scene, const Scene* truth, const std::string& prefix,
                  std::map<std::string, json>* out) {
  int fuses = 0, stands = 0, filled = 0;
  for (const auto& o : scene.objects) {
    (o.kind.rfind("fuse", 0) == 0 ? fuses : stands) += 1;
    filled += static_cast<int>(o.filled.size());
  }
  (*out)[prefix + ".objects"] = scene.objects.size();
  (*out)[prefix + ".fuses"] = fuses;
  (*out)[prefix + ".stands"] = stands;
  (*out)[prefix + ".filled_holes"] = filled;
  if (truth == nullptr) return;
  std::vector<bool> used(scene.objects.size(), false);
  std::vector<double> errors;
  int kind_correct = 0;
  for (const auto& t : truth->objects) {
    int best = -1;
    double best_d = 0.010;
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
      if (used[i]) continue;
      const double d = (scene.objects[i].position - t.position).head<2>().norm();
      if (d <= best_d) {
        best_d = d;
        best = static_cast<int>(i);
      }
    }
    if (best < 0) continue;
    used[best] = true;
    errors.push_back(best_d * 1e3);
    kind_correct += scene.objects[best].kind == t.kind ? 1 : 0;
  }
  (*out)[prefix + ".matched"] = errors.size();
  (*out)[prefix + ".missed"] = truth->objects.size() - errors.size();
  (*out)[prefix + ".spurious"] = scene.objects.size() - errors.size();
  (*out)[prefix + ".kind_correct"] = kind_correct;
  if (!errors.empty()) {
    (*out)[prefix + ".position_error_median_mm"] = Median(errors);
    (*out)[prefix + ".position_error_max_mm"] = *std::max_element(errors.begin(), errors.end());
  }
}

std::string Format(const json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number_float()) {
    char buf[64];
    std::snprintf(buf, sizeof(buf), "%.6g", v.get<double>());
    return buf;
  }
  return v.dump();
}

// Runs one stage with its output in `log`; returns its exit status.
int RunStage(const fs::path& exe, const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> argv_s{exe.string()};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  // The user's store is not the regression's business.
  argv_s.push_back("--store");
  argv_s.push_back("none");
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) throw Error("regress: cannot start " + exe.string());
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      ::close(fd);
    }
    ::execv(argv[0], argv.data());
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::string LastLine(const fs::path& log) {
  std::string text;
  try {
    text = ReadFile(log);
  } catch (const Error&) {
    return "";
  }
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  const std::size_t nl = text.find_last_of('\n');
  return nl == std::string::npos ? text : text.substr(nl + 1);
}

bool Contains(const std::string& s, const char* part) { return s.find(part) != std::string::npos; }

}  // namespace

BaselineEntry DefaultEntry(const std::string& key, const json& value) {
  BaselineEntry e;
  e.value = value;
  const std::string last = LastComponent(key);
  if (Contains(key, "sha256")) {
    e.digest = true;  // a different CPU moves a trajectory sample's last bits
    return e;
  }
  if (!value.is_number()) return e;  // verdicts, statuses, kinds: equal
  const bool count = value.is_number_integer() || value.is_number_unsigned();
  e.floor = Contains(key, "clearance");
  e.effort = count && (last == "evaluations" || last == "schedules_evaluated" ||
                       last == "pmp_reaches" || Contains(last, "nodes"));
  const std::string step = key.substr(0, key.find('/'));
  // What the cell achieves and what is generated from seeds alone is exact.
  if (step == "scene") return e;
  if (step == "babble" || step == "babble-body") {
    // The true kinematics: only the last bits of a point move between CPUs.
    if (!count) e.rel = 1e-6;
    return e;
  }
  if (count && (Contains(last, "assemblies") || last == "parts_inserted" || last == "insertions" ||
                last == "relocations")) {
    return e;
  }
  if (step == "perceive") {
    if (count) return e;  // objects found, matched, missed, kinds right
    e.abs = 0.5;          // mm: position errors
    e.rel = 0.5;
    return e;
  }
  if (step == "train-body") {
    // Levenberg-Marquardt from the same seed follows another path on a CPU that rounds
    // differently (FMA, AVX-512), and a few epochs amplify that: loose, but a model that got
    // much worse (or an epoch count that halved) still fails.
    if (count) {
      const bool fixed = Contains(key, "samples") || last == "parameters" || last == "seed";
      if (!fixed) {
        e.rel = 0.5;
        e.abs = 2;
      }
      return e;
    }
    e.rel = 0.5;
    e.abs = 0.05;  // mm
    return e;
  }
  if (step == "calibrate" && count) {
    // Its LM stops on a tolerance: the evaluation count follows the CPU's rounding (FMA, AVX-512).
    e.rel = 0.5, e.abs = 4;
    return e;
  }
  if (step == "train-space") {
    e.rel = count ? 0.05 : 0.25;  // neurons, edges; quantisation error, coverage (m)
    e.abs = count ? 2 : 1e-4;
    return e;
  }
  // Planned and simulated quantities: makespans, waits, reaches, clearances, timing samples.
  e.rel = 0.25;
  e.abs = count ? 2 : 1e-3;
  return e;
}

bool RegressOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (profile != "quick" && profile != "full") return fail("profile: quick or full");
  if (baseline.empty()) return fail("baseline: name the baseline file");
  if (work_dir.empty()) return fail("work_dir: name a directory for the pipeline's outputs");
  if (bin_dir.empty()) return fail("bin_dir: where the stage executables are");
  return true;
}

Baseline ReadBaseline(const std::string& path) {
  const json j = ReadJsonFile(path);
  JsonFields f(j, path);
  f.RequireFormat(kBaselineFormat);
  Baseline b;
  b.profile = f.String("profile");
  Require(b.profile == "quick" || b.profile == "full", path, "profile must be quick or full");
  Require(f.Has("entries") && f.raw().at("entries").is_object(), path,
          "entries: must be an object");
  const json& entries = f.raw().at("entries");
  for (auto it = entries.begin(); it != entries.end(); ++it) {
    const std::string where = path + ": entries." + it.key();
    Require(it.value().is_object() && it.value().contains("value"), where,
            "needs {\"value\": ...}");
    BaselineEntry e;
    e.value = it.value().at("value");
    Require(e.value.is_number() || e.value.is_string() || e.value.is_boolean(), where,
            "value must be a number, string or boolean");
    if (e.value.is_number_float()) {
      Require(std::isfinite(e.value.get<double>()), where, "value is not finite");
    }
    for (const char* k : {"abs", "rel"}) {
      if (!it.value().contains(k)) continue;
      const json& t = it.value().at(k);
      Require(t.is_number() && t.get<double>() >= 0.0, where,
              std::string(k) + " must be a number >= 0");
      (std::string(k) == "abs" ? e.abs : e.rel) = t.get<double>();
    }
    for (auto [k, flag] : {std::pair<const char*, bool*>{"digest", &e.digest},
                           {"floor", &e.floor},
                           {"effort", &e.effort}}) {
      if (!it.value().contains(k)) continue;
      Require(it.value().at(k).is_boolean(), where, std::string(k) + " must be true or false");
      *flag = it.value().at(k).get<bool>();
    }
    b.entries[it.key()] = e;
  }
  return b;
}

void WriteBaseline(const std::string& path, const Baseline& baseline) {
  json entries = json::object();
  for (const auto& [k, e] : baseline.entries) {
    json v = {{"value", e.value}};
    if (e.abs > 0) v["abs"] = e.abs;
    if (e.rel > 0) v["rel"] = e.rel;
    if (e.digest) v["digest"] = true;
    if (e.floor) v["floor"] = true;
    if (e.effort) v["effort"] = true;
    entries[k] = v;
  }
  const json j = {{"format", kBaselineFormat}, {"profile", baseline.profile}, {"entries", entries}};
  WriteFileAtomic(path, j.dump(2) + "\n");
}

std::map<std::string, json> CollectMetrics(const RegressProfile& profile, const fs::path& run_dir) {
  std::map<std::string, json> out;
  const Catalogue catalogue = DefaultCatalogue();
  for (const RegressStep& step : profile.steps) {
    const fs::path artifact = run_dir / step.artifact;
    std::error_code ec;
    if (fs::is_directory(artifact, ec)) {
      const fs::path manifest = artifact / "manifest.json";
      if (fs::exists(manifest)) {
        AddComparable(ReadJsonFile(manifest.string()).value("metrics", json::object()), step.name,
                      false, &out);
      }
      if (fs::exists(artifact / "report.json")) {
        AddComparable(ReadJsonFile((artifact / "report.json").string()), step.name + "/report",
                      true, &out);
      }
      if (fs::exists(artifact / "program.json")) {
        out[step.name + "/program.json#sha256"] = Sha256OfFile(artifact / "program.json");
      }
    } else if (fs::is_regular_file(artifact, ec) && artifact.extension() == ".json") {
      const Scene scene = ReadScene(artifact.string(), catalogue);
      if (!step.truth.empty() && fs::exists(run_dir / step.truth)) {
        const Scene truth = ReadScene((run_dir / step.truth).string(), catalogue);
        SceneMetrics(scene, &truth, step.name, &out);
      } else {
        SceneMetrics(scene, nullptr, step.name, &out);
      }
    }
  }
  return out;
}

void Compare(const Baseline& baseline, const std::map<std::string, json>& now, bool strict_digests,
             bool report_new, RegressSummary* summary_out) {
  RegressSummary& summary = *summary_out;
  for (const auto& [key, e] : baseline.entries) {
    RegressRow row;
    row.key = key;
    row.baseline = Format(e.value);
    ++summary.compared;
    const auto it = now.find(key);
    if (it == now.end()) {
      row.now = "-";
      row.change = "missing";
      row.failed = true;
    } else if (e.value.is_number() && it->second.is_number()) {
      const double b = e.value.get<double>(), n = it->second.get<double>();
      const double allowed = std::max(e.abs, e.rel * std::abs(b));
      row.now = Format(it->second);
      char buf[64];
      // A percentage of a value that is itself within its tolerance of zero says nothing.
      if (std::abs(b) > allowed && b != 0.0) {
        std::snprintf(buf, sizeof(buf), "%+.1f %%", 100.0 * (n - b) / std::abs(b));
      } else {
        std::snprintf(buf, sizeof(buf), "%+.3g", n - b);
      }
      row.change = n == b ? "" : buf;  // unchanged rows stay out of the table
      std::snprintf(buf, sizeof(buf), e.floor ? "-%.3g" : "%.3g", allowed);
      row.tolerance = e.effort ? (strict_digests ? std::string(buf) : "reported") : buf;
      const bool within = e.floor ? n >= b - allowed : std::abs(n - b) <= allowed;
      row.failed = !within && (!e.effort || strict_digests);
    } else {
      row.now = Format(it->second);
      const bool same = it->second == e.value;
      row.change = same ? "" : "changed";
      row.tolerance = e.digest ? (strict_digests ? "equal" : "reported") : "equal";
      row.failed = !same && (!e.digest || strict_digests);
    }
    summary.failed += row.failed ? 1 : 0;
    summary.rows.push_back(row);
  }
  for (const auto& [key, v] : now) {
    if (!baseline.entries.count(key) && report_new) {
      summary.rows.push_back({key, "-", Format(v), "new", "", false});
    }
  }
  io::StableSort(summary.rows.begin(), summary.rows.end(),
                 [](const RegressRow& a, const RegressRow& b) { return a.failed > b.failed; });
}

RegressSummary RunRegress(const RegressOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw Error("regress: " + error);
  const auto start = std::chrono::steady_clock::now();
  Baseline baseline;
  const bool have_baseline = fs::exists(options.baseline);
  if (have_baseline) {
    baseline = ReadBaseline(options.baseline.string());
    Require(baseline.profile == options.profile, options.baseline.string(),
            "is a " + baseline.profile + " baseline; run with --profile " + baseline.profile);
  } else {
    Require(options.update, options.baseline.string(),
            "no such baseline (create it with --update)");
  }
  const RegressProfile profile = PinnedProfile(options.profile);
  // A fresh run directory: stages refuse to overwrite, and stale outputs must not be compared.
  // Only a directory an earlier run marked as its own is replaced, never anything else.
  std::error_code ec;
  RemoveStaleStaging(options.work_dir);  // a killed run's earlier work directory, renamed aside
  if (fs::exists(options.work_dir, ec) && !fs::is_empty(options.work_dir, ec)) {
    Require(fs::exists(options.work_dir / kWorkMarker), options.work_dir.string(),
            "exists and is not a regress work directory (no " + std::string(kWorkMarker) +
                "); name another --work or remove it");
    // Renamed aside before it is removed: a run killed while removing would otherwise leave
    // the earlier run's artifacts half deleted under their final names.
    const fs::path old = TemporarySibling(options.work_dir);
    fs::rename(options.work_dir, old, ec);
    if (ec) throw Error(options.work_dir.string() + ": cannot replace: " + ec.message());
    fs::remove_all(old, ec);
  }
  fs::create_directories(options.work_dir / "logs", ec);
  if (ec) throw Error(options.work_dir.string() + ": " + ec.message());
  WriteFileAtomic(options.work_dir / kWorkMarker,
                  "bodyspace regress work directory; replaced by the next run\n");
  const fs::path run_dir = fs::absolute(options.work_dir);

  RegressSummary summary;
  Progress progress("regress", static_cast<std::int64_t>(profile.steps.size()));
  for (std::size_t i = 0; i < profile.steps.size(); ++i) {
    const RegressStep& step = profile.steps[i];
    const fs::path exe = options.bin_dir / ("bodyspace-" + step.stage);
    if (!fs::exists(exe)) {
      throw Error("regress: step " + step.name + ": " + exe.string() + " is not built");
    }
    std::vector<std::string> args;
    for (std::string a : step.args) {
      const std::size_t at = a.find("{out}");
      if (at != std::string::npos) a.replace(at, 5, run_dir.string());
      args.push_back(a);
    }
    std::string log_name = step.name;
    std::replace(log_name.begin(), log_name.end(), '/', '_');
    const fs::path log = run_dir / "logs" / (log_name + ".log");
    const int status = RunStage(exe, args, log);
    if (std::find(step.accepted_status.begin(), step.accepted_status.end(), status) ==
        step.accepted_status.end()) {
      throw Error("regress: step " + step.name + " exited " + std::to_string(status) + ": " +
                  LastLine(log) + " (log: " + log.string() + ")");
    }
    ++summary.steps_run;
    progress.Update(static_cast<std::int64_t>(i + 1), step.name);
  }
  progress.Finish();
  const std::map<std::string, json> now = CollectMetrics(profile, run_dir);

  if (options.update) {
    Baseline fresh;
    fresh.profile = options.profile;
    for (const auto& [k, v] : now) {
      BaselineEntry e = DefaultEntry(k, v);
      // Keep hand-tuned tolerances of entries that stay.
      if (auto it = baseline.entries.find(k); it != baseline.entries.end()) {
        e.abs = it->second.abs;
        e.rel = it->second.rel;
        e.digest = it->second.digest;
      }
      // floor and effort say what a metric is, not how loose it may be: always DefaultEntry's.
      fresh.entries[k] = e;
    }
    WriteBaseline(options.baseline.string(), fresh);
    summary.updated = true;
  }

  Compare(baseline, now, options.strict_digests, have_baseline, &summary);
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

std::string RegressSummary::BriefReport() const {
  std::ostringstream s;
  s << (updated ? "updated" : (Ok() ? "ok" : "REGRESSED")) << ": " << failed << " of " << compared
    << " baseline values moved beyond their tolerance (" << steps_run << " steps, "
    << static_cast<int>(std::round(seconds)) << " s)" << (updated ? "; baseline rewritten" : "");
  return s.str();
}

std::string RegressSummary::FullReport() const {
  std::ostringstream s;
  char line[512];
  std::snprintf(line, sizeof(line), "  %-58s %14s %14s %10s %10s\n", "metric", "baseline", "now",
                "change", "tolerance");
  s << line;
  for (const RegressRow& r : rows) {
    if (!r.failed && r.change.empty()) continue;  // unchanged: not worth a line
    std::snprintf(line, sizeof(line), "%c %-58s %14s %14s %10s %10s\n", r.failed ? '!' : ' ',
                  r.key.substr(0, 58).c_str(), r.baseline.substr(0, 14).c_str(),
                  r.now.substr(0, 14).c_str(), r.change.c_str(), r.tolerance.c_str());
    s << line;
  }
  s << BriefReport() << "\n";
  return s.str();
}

}  // namespace bodyspace::io
