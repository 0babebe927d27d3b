#pragma once

#include <string>
#include <vector>

#include "io/babble_log.h"
#include "io/tracker_log.h"

namespace bodyspace::datasets {

struct TrackerJoinSummary {
  int joined = 0;   // samples whose TCP now comes from the tracker
  int dropped = 0;  // samples the tracker did not cover
};

// Replaces the TCP of each log sample by the tracker's position at the sample's host time
// (`(*host_time)[i]`, s since the UNIX epoch; kept in step with the log's rows), interpolated
// linearly between the two tracker samples around it when they are at most `max_gap` s apart;
// samples without such a pair are dropped (the recorded kinematic TCP would silently mix two
// sources). The flange keeps the kinematic value. Throws Error naming `source` when no sample is
// covered (unsynchronised clocks, the wrong file).
TrackerJoinSummary JoinTracker(const io::TrackerLog& tracker, const std::string& source,
                               std::vector<double>* host_time, double max_gap, io::BabbleLog* log);

}  // namespace bodyspace::datasets
