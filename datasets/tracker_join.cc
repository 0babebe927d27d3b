#include "datasets/tracker_join.h"

#include <algorithm>
#include <cassert>
#include <sstream>

#include "io/error.h"

namespace bodyspace::datasets {

TrackerJoinSummary JoinTracker(const io::TrackerLog& tracker, const std::string& source,
                               std::vector<double>* host_time_rows, double max_gap,
                               io::BabbleLog* log) {
  const std::vector<double>& host_time = *host_time_rows;
  assert(static_cast<int>(host_time.size()) == log->size());
  TrackerJoinSummary summary;
  std::vector<int> keep;
  std::vector<Eigen::Vector3d> tcp;
  const double* begin = tracker.t.data();
  const double* end = begin + tracker.size();
  for (int i = 0; i < log->size(); ++i) {
    const double t = host_time[static_cast<std::size_t>(i)];
    const double* hi = std::lower_bound(begin, end, t);
    if (hi == end || (hi == begin && *hi != t)) continue;
    const int k1 = static_cast<int>(hi - begin);
    const int k0 = *hi == t ? k1 : k1 - 1;
    if (tracker.t[k1] - tracker.t[k0] > max_gap) continue;
    const double w = k1 == k0 ? 0.0 : (t - tracker.t[k0]) / (tracker.t[k1] - tracker.t[k0]);
    keep.push_back(i);
    tcp.push_back((1.0 - w) * tracker.p.row(k0).transpose() + w * tracker.p.row(k1).transpose());
  }
  summary.joined = static_cast<int>(keep.size());
  summary.dropped = log->size() - summary.joined;
  if (summary.joined == 0) {
    std::ostringstream s;
    s.precision(15);
    s << source << ": the tracker covers none of the " << log->size() << " samples (tracker "
      << tracker.t[0] << " .. " << tracker.t[tracker.size() - 1] << " s, samples "
      << (host_time.empty() ? 0.0 : host_time.front()) << " .. "
      << (host_time.empty() ? 0.0 : host_time.back())
      << " s on the UNIX clock; are the clocks synchronised, and is it this run's file?)";
    throw Error(s.str());
  }
  io::BabbleLog out;
  out.Resize(summary.joined);
  std::vector<double> kept_time;
  for (int j = 0; j < summary.joined; ++j) {
    const int i = keep[static_cast<std::size_t>(j)];
    out.t[j] = log->t[i];
    out.q.row(j) = log->q.row(i);
    out.tcp.row(j) = tcp[static_cast<std::size_t>(j)].transpose();
    out.flange.row(j) = log->flange.row(i);
    kept_time.push_back(host_time[static_cast<std::size_t>(i)]);
  }
  *log = std::move(out);
  *host_time_rows = std::move(kept_time);
  return summary;
}

}  // namespace bodyspace::datasets
