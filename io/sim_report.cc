#include "io/sim_report.h"

#include <cmath>
#include <sstream>

#include "io/atomic_file.h"
#include "io/error.h"
#include "io/json_fields.h"

namespace bodyspace::io {
using nlohmann::json;

namespace {

constexpr ViolationKind kAllKinds[] = {
    ViolationKind::kJointLimit, ViolationKind::kJointSpeed, ViolationKind::kJointAcceleration,
    ViolationKind::kArmArm,     ViolationKind::kArmTable,   ViolationKind::kArmObject,
    ViolationKind::kPartObject, ViolationKind::kPartTable,  ViolationKind::kGrasp,
    ViolationKind::kRelease,    ViolationKind::kDeadlock,   ViolationKind::kMismatch};
constexpr SimVerdict kAllVerdicts[] = {SimVerdict::kOk, SimVerdict::kUnsafe, SimVerdict::kIncorrect,
                                       SimVerdict::kError};

json OptionalNumber(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

std::optional<double> ReadOptionalNumber(const JsonFields& f, const std::string& key) {
  if (!f.Has(key) || f.raw().at(key).is_null()) return std::nullopt;
  return f.Number(key);
}

json ClearanceToJson(const SimClearance& c) {
  if (!c.measured) return nullptr;
  return {{"distance", c.distance}, {"time", c.time}, {"arms", c.arms}, {"links", c.links}};
}

SimClearance ClearanceFromJson(const JsonFields& f, const std::string& key) {
  SimClearance c;
  if (!f.Has(key) || f.raw().at(key).is_null()) return c;
  const JsonFields cf = f.Child(key);
  c.measured = true;
  c.distance = cf.Number("distance");
  c.time = cf.Number("time");
  c.arms = cf.Strings("arms");
  c.links = cf.Strings("links");
  return c;
}

double NonNegative(const JsonFields& f, const std::string& key) {
  const double v = f.Number(key);
  if (v < 0) f.Fail(key, "must not be negative");
  return v;
}

}  // namespace

const char* SimVerdictName(SimVerdict verdict) {
  switch (verdict) {
    case SimVerdict::kOk:
      return "ok";
    case SimVerdict::kUnsafe:
      return "unsafe";
    case SimVerdict::kIncorrect:
      return "incorrect";
    case SimVerdict::kError:
      return "error";
  }
  return "unknown";
}

const char* ViolationKindName(ViolationKind kind) {
  switch (kind) {
    case ViolationKind::kJointLimit:
      return "joint-limit";
    case ViolationKind::kJointSpeed:
      return "joint-speed";
    case ViolationKind::kJointAcceleration:
      return "joint-acceleration";
    case ViolationKind::kArmArm:
      return "arm-arm";
    case ViolationKind::kArmTable:
      return "arm-table";
    case ViolationKind::kArmObject:
      return "arm-object";
    case ViolationKind::kPartObject:
      return "part-object";
    case ViolationKind::kPartTable:
      return "part-table";
    case ViolationKind::kGrasp:
      return "grasp";
    case ViolationKind::kRelease:
      return "release";
    case ViolationKind::kDeadlock:
      return "deadlock";
    case ViolationKind::kMismatch:
      return "mismatch";
  }
  return "unknown";
}

SimVerdict VerdictOf(ViolationKind kind) {
  switch (kind) {
    case ViolationKind::kGrasp:
    case ViolationKind::kRelease:
      return SimVerdict::kIncorrect;
    case ViolationKind::kDeadlock:
    case ViolationKind::kMismatch:
      return SimVerdict::kError;
    default:
      return SimVerdict::kUnsafe;
  }
}

json SimReportToJson(const SimReport& r) {
  json j;
  j["format"] = kSimReportFormat;
  j["verdict"] = SimVerdictName(r.verdict);
  j["message"] = r.message;
  j["cell"] = r.cell;
  j["scene_sha256"] = r.scene_sha256;
  j["makespan"] = r.makespan;
  j["planned_makespan"] = r.planned_makespan;
  j["assemblies_completed"] = r.assemblies_completed;
  j["parts_inserted"] = r.parts_inserted;
  j["stands"] = json::array();
  for (const auto& s : r.stands) {
    j["stands"].push_back({{"stand", s.stand},
                           {"holes", s.holes},
                           {"filled_before", s.filled_before},
                           {"filled_after", s.filled_after},
                           {"inserted", s.inserted},
                           {"complete", s.complete}});
  }
  j["min_arm_clearance"] = ClearanceToJson(r.min_arm_clearance);
  j["min_object_clearance"] = ClearanceToJson(r.min_object_clearance);
  j["arms"] = json::array();
  for (const auto& a : r.arms) {
    json ja = {{"name", a.name},
               {"busy", a.busy},
               {"waiting", a.waiting},
               {"idle", a.idle},
               {"path_length", a.path_length}};
    ja["steps"] = json::array();
    for (const auto& s : a.steps) {
      ja["steps"].push_back({{"index", s.index},
                             {"type", s.type},
                             {"start", s.start},
                             {"end", s.end},
                             {"planned_start", s.planned_start},
                             {"planned_end", s.planned_end},
                             {"label", s.label},
                             {"ok", s.ok}});
    }
    j["arms"].push_back(ja);
  }
  j["violations"] = json::array();
  for (const auto& v : r.violations) {
    j["violations"].push_back({{"kind", ViolationKindName(v.kind)},
                               {"time", v.time},
                               {"end_time", v.end_time},
                               {"worst_time", v.worst_time},
                               {"arms", v.arms},
                               {"links", v.links},
                               {"step", v.step ? json(*v.step) : json(nullptr)},
                               {"distance", OptionalNumber(v.distance)},
                               {"limit", OptionalNumber(v.limit)},
                               {"message", v.message},
                               {"where", {v.where.x(), v.where.y(), v.where.z()}}});
  }
  j["warnings"] = r.warnings;
  j["options"] = r.options;
  j["samples"] = r.samples;
  j["wall_time"] = r.wall_time;
  return j;
}

SimReport SimReportFromJson(const json& j, const std::string& source) {
  JsonFields f(j, source);
  f.RequireFormat(kSimReportFormat);
  SimReport r;
  const std::string verdict = f.String("verdict");
  bool known = false;
  for (SimVerdict v : kAllVerdicts) {
    if (verdict == SimVerdictName(v)) r.verdict = v, known = true;
  }
  if (!known) f.Fail("verdict", "unknown verdict \"" + verdict + "\"");
  r.message = f.String("message");
  r.cell = f.String("cell");
  r.scene_sha256 = f.String("scene_sha256");
  r.makespan = NonNegative(f, "makespan");
  r.planned_makespan = NonNegative(f, "planned_makespan");
  r.assemblies_completed = f.Int("assemblies_completed");
  r.parts_inserted = f.Int("parts_inserted");
  if (r.assemblies_completed < 0) f.Fail("assemblies_completed", "must not be negative");
  if (r.parts_inserted < 0) f.Fail("parts_inserted", "must not be negative");
  for (const JsonFields& s : f.Array("stands")) {
    SimStandRecord st;
    st.stand = s.String("stand");
    st.holes = s.Int("holes");
    st.filled_before = s.Int("filled_before");
    st.filled_after = s.Int("filled_after");
    if (st.holes < 0 || st.filled_before < 0 || st.filled_before > st.holes ||
        st.filled_after < 0 || st.filled_after > st.holes) {
      s.Fail("filled_after", "hole counts must lie in [0, holes]");
    }
    st.inserted = s.Strings("inserted");
    st.complete = s.Bool("complete");
    r.stands.push_back(st);
  }
  r.min_arm_clearance = ClearanceFromJson(f, "min_arm_clearance");
  r.min_object_clearance = ClearanceFromJson(f, "min_object_clearance");
  for (const JsonFields& a : f.Array("arms")) {
    SimArmRecord ar;
    ar.name = a.String("name");
    ar.busy = NonNegative(a, "busy");
    ar.waiting = NonNegative(a, "waiting");
    ar.idle = NonNegative(a, "idle");
    ar.path_length = NonNegative(a, "path_length");
    for (const JsonFields& s : a.Array("steps")) {
      SimStepRecord sr;
      sr.index = s.Int("index");
      sr.type = s.String("type");
      sr.start = s.Number("start");
      sr.end = s.Number("end");
      if (sr.end < sr.start) s.Fail("end", "before start");
      sr.planned_start = s.Number("planned_start");
      sr.planned_end = s.Number("planned_end");
      sr.label = s.String("label");
      sr.ok = s.Bool("ok");
      ar.steps.push_back(sr);
    }
    r.arms.push_back(ar);
  }
  for (const JsonFields& v : f.Array("violations")) {
    SimViolation sv;
    const std::string kind = v.String("kind");
    bool found = false;
    for (ViolationKind k : kAllKinds) {
      if (kind == ViolationKindName(k)) sv.kind = k, found = true;
    }
    if (!found) v.Fail("kind", "unknown violation kind \"" + kind + "\"");
    sv.time = v.Number("time");
    sv.end_time = v.Number("end_time");
    sv.worst_time = v.Number("worst_time");
    if (sv.end_time < sv.time) v.Fail("end_time", "before time");
    sv.arms = v.Strings("arms");
    sv.links = v.Strings("links");
    if (v.Has("step") && !v.raw().at("step").is_null()) sv.step = v.Int("step");
    sv.distance = ReadOptionalNumber(v, "distance");
    sv.limit = ReadOptionalNumber(v, "limit");
    sv.message = v.String("message");
    sv.where = v.Vector("where", 3);
    r.violations.push_back(sv);
  }
  r.warnings = f.Strings("warnings");
  if (f.Has("options")) r.options = j.at("options");
  r.samples = f.Int("samples");
  r.wall_time = NonNegative(f, "wall_time");
  return r;
}

SimReport ReadSimReport(std::istream& in, const std::string& source) {
  std::ostringstream s;
  s << in.rdbuf();
  return SimReportFromJson(ParseJson(s.str(), source), source);
}

SimReport ReadSimReport(const std::string& path) {
  return SimReportFromJson(ReadJsonFile(path), path);
}

void WriteSimReport(std::ostream& out, const SimReport& report) {
  out << SimReportToJson(report).dump(2) << "\n";
}

void WriteSimReport(const std::string& path, const SimReport& report) {
  WriteFileAtomic(path, SimReportToJson(report).dump(2) + "\n");
}

}  // namespace bodyspace::io
