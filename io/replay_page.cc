#include "io/replay_page.h"

#include <cmath>

#include "io/atomic_file.h"
#include "io/error.h"
#include "io/three_js.h"

namespace bodyspace::io {
namespace detail {
// The page's style and script (io/replay_page_script.cc).
extern const char* const kReplayStyle;
extern const char* const kReplayScript;
}  // namespace detail

namespace {

// 0.1 mm and 1 ms are below what a page can show, and shortest-form printing of the rounded
// numbers keeps a 30 s program's frames to a few hundred kilobytes.
double Round(double v, double unit) { return std::round(v / unit) * unit; }
double L(double metres) { return Round(metres, 1e-4); }
double T(double seconds) { return Round(seconds, 1e-3); }

nlohmann::json Point(const Eigen::Vector3d& p) { return {L(p.x()), L(p.y()), L(p.z())}; }

void AppendSegment(const ReplaySegment& s, nlohmann::json* out) {
  for (int i = 0; i < 3; ++i) out->push_back(L(s.a[i]));
  for (int i = 0; i < 3; ++i) out->push_back(L(s.b[i]));
}

nlohmann::json ApproachJson(const ReplayApproach& a) {
  return {{"d", L(a.distance)},
          {"t", T(a.time)},
          {"arms", {a.arm_a, a.arm_b}},
          {"links", {a.link_a, a.link_b}},
          {"p",
           {L(a.point_a.x()), L(a.point_a.y()), L(a.point_a.z()), L(a.point_b.x()),
            L(a.point_b.y()), L(a.point_b.z())}}};
}

// Text inside <script> ends at the first "</": JSON may write "<\/" for it.
std::string EscapeForScript(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '<' && i + 1 < text.size() && text[i + 1] == '/') {
      out += "<\\/";
      ++i;
    } else {
      out += text[i];
    }
  }
  return out;
}

std::string EscapeHtml(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

}  // namespace

nlohmann::json ReplayToJson(const ReplayData& data) {
  nlohmann::json j;
  j["format"] = kReplayFormat;
  j["title"] = data.title;
  j["source"] = data.source;
  j["makespan"] = T(data.makespan);
  j["rate"] = data.rate;
  j["notes"] = data.notes;
  nlohmann::json violations = nlohmann::json::array();
  for (const ReplayViolation& v : data.violations) {
    violations.push_back(
        {{"t0", Round(v.start, 1e-3)},
         {"t1", Round(v.end, 1e-3)},
         {"p", {Round(v.where.x(), 1e-4), Round(v.where.y(), 1e-4), Round(v.where.z(), 1e-4)}},
         {"message", v.message}});
  }
  j["violations"] = violations;
  j["camera"] = {{"position", Point(data.camera_position)},
                 {"forward",
                  {Round(data.camera_forward.x(), 1e-3), Round(data.camera_forward.y(), 1e-3),
                   Round(data.camera_forward.z(), 1e-3)}}};
  nlohmann::json arms = nlohmann::json::array();
  for (const ReplayArm& a : data.arms) {
    nlohmann::json radii = nlohmann::json::array();
    for (double r : a.radii) radii.push_back(L(r));
    arms.push_back({{"name", a.name},
                    {"colour", a.colour},
                    {"capsules", a.capsule_names},
                    {"radii", radii},
                    {"base", Point(a.base)}});
  }
  j["arms"] = arms;
  nlohmann::json solids = nlohmann::json::array();
  for (const ReplaySolid& s : data.solids) {
    nlohmann::json o = {{"id", s.id},
                        {"role", s.role},
                        {"shape", s.cylinder ? "cylinder" : "box"},
                        {"position", Point(s.position)},
                        {"size", Point(s.size)},
                        {"yaw", Round(s.yaw, 1e-4)},
                        {"from", T(s.t_from)}};
    if (s.t_to < 1e299) o["to"] = T(s.t_to);
    solids.push_back(o);
  }
  j["solids"] = solids;
  nlohmann::json events = nlohmann::json::array();
  for (const ReplayEvent& e : data.events) {
    events.push_back({{"arm", e.arm},
                      {"type", e.type},
                      {"start", T(e.start)},
                      {"end", T(e.end)},
                      {"label", e.label}});
  }
  j["events"] = events;
  // Frames as flat arrays: t, then per arm its capsules' end points (6 numbers each), the held
  // part (7 numbers or null), and the closest approach (or null).
  nlohmann::json frames = nlohmann::json::array();
  for (const ReplayFrame& f : data.frames) {
    nlohmann::json arm_points = nlohmann::json::array();
    nlohmann::json held = nlohmann::json::array();
    for (std::size_t a = 0; a < f.arms.size(); ++a) {
      nlohmann::json points = nlohmann::json::array();
      for (const ReplaySegment& s : f.arms[a]) AppendSegment(s, &points);
      arm_points.push_back(points);
      if (a < f.held.size() && f.held[a]) {
        nlohmann::json h = nlohmann::json::array();
        AppendSegment(*f.held[a], &h);
        h.push_back(L(f.held[a]->radius));
        held.push_back(h);
      } else {
        held.push_back(nullptr);
      }
    }
    nlohmann::json tcp = nlohmann::json::array();
    for (const Eigen::Vector3d& p : f.tcp) tcp.push_back({L(p.x()), L(p.y()), L(p.z())});
    frames.push_back({{"t", T(f.time)},
                      {"arms", arm_points},
                      {"tcp", tcp},
                      {"held", held},
                      {"approach", f.approach ? ApproachJson(*f.approach) : nlohmann::json()}});
  }
  j["frames"] = frames;
  j["min_approach"] = data.min_approach ? ApproachJson(*data.min_approach) : nlohmann::json();
  j["three_js"] = std::string(ThreeJsVersion());
  return j;
}

std::string ReplayPageHtml(const ReplayData& data) {
  const std::string three = ThreeJsSource();
  std::string html;
  html.reserve(three.size() + (std::size_t{1} << 20));
  html += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>";
  html += EscapeHtml(data.title.empty() ? "bodyspace replay" : data.title);
  html += "</title>\n<style>";
  html += detail::kReplayStyle;
  html += "</style>\n</head>\n<body>\n";
  if (three.empty()) {
    html += "<p class=\"notice\">three.js was not available when this build was made (";
    html += EscapeHtml(std::string(ThreeJsUnavailableReason()));
    html += "): the cell is drawn with a plain 2D canvas.</p>\n";
  } else {
    html += "<script>/* three.js " + std::string(ThreeJsVersion()) +
            ", MIT licence, Copyright 2010-2023 Three.js Authors */\n";
    html += three;
    html += "\n</script>\n";
  }
  html += kReplayDataBegin;
  html += EscapeForScript(ReplayToJson(data).dump());
  html += kReplayDataEnd;
  html += "\n<script>";
  html += detail::kReplayScript;
  html += "</script>\n</body>\n</html>\n";
  return html;
}

void WriteReplayPage(const std::filesystem::path& path, const ReplayData& data) {
  WriteFileAtomic(path, ReplayPageHtml(data));
}

nlohmann::json ReplayJsonFromPage(const std::string& html) {
  const std::size_t begin = html.find(kReplayDataBegin);
  if (begin == std::string::npos) throw Error("replay page: no embedded replay data");
  const std::size_t from = begin + std::string(kReplayDataBegin).size();
  const std::size_t end = html.find(kReplayDataEnd, from);
  if (end == std::string::npos) throw Error("replay page: the replay data is not closed");
  try {
    return nlohmann::json::parse(html.substr(from, end - from));
  } catch (const nlohmann::json::exception& e) {
    throw Error(std::string("replay page: the replay data does not parse: ") + e.what());
  }
}

}  // namespace bodyspace::io
