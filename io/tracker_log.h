#pragma once

#include <Eigen/Core>
#include <istream>
#include <string>
#include <vector>

namespace bodyspace::io {

// The columns of an external tracker's CSV (laser tracker, motion capture), in order.
inline constexpr const char* kTrackerColumns = "t,x,y,z";

// Tool-point positions measured by an external tracker: t in s on the recording host's UNIX
// clock (seconds since the epoch, the clock babbling stamps its samples with; both machines
// must be synchronised, NTP or PTP), x, y, z in m in the cell's world frame.
struct TrackerLog {
  Eigen::VectorXd t;
  Eigen::Matrix<double, Eigen::Dynamic, 3> p;
  int size() const { return static_cast<int>(t.size()); }
};

// Validates the header (exactly kTrackerColumns), four numeric finite columns per row, strictly
// increasing time and positions within 10 m of the origin. Errors name `source` and the line.
TrackerLog ReadTrackerLog(const std::string& path);
TrackerLog ReadTrackerLog(std::istream& in, const std::string& source);

// host_time.csv of a real-arm babble artifact: the header "host_time_s", then the host's receive
// time of each babble.csv row (s since the UNIX epoch, 17 digits), so a tracker can be joined
// after the fact. Written atomically.
void WriteHostTimes(const std::string& path, const std::vector<double>& host_time);

}  // namespace bodyspace::io
