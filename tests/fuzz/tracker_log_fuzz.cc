// An external tracker's CSV (t,x,y,z).
#include "io/tracker_log.h"
#include "tests/fuzz/fuzz_util.h"

BODYSPACE_FUZZ_STREAM_READER(bodyspace::io::ReadTrackerLog(in, "fuzz/tracker.csv"))
