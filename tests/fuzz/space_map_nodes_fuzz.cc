// A space map's nodes.csv.
#include "io/space_map_format.h"
#include "tests/fuzz/fuzz_util.h"

BODYSPACE_FUZZ_STREAM_READER(bodyspace::io::ReadSpaceMapNodes(in, "fuzz/nodes.csv"))
