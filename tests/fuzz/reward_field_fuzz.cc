// A reward field's rewards.csv.
#include "io/reward_field_format.h"
#include "tests/fuzz/fuzz_util.h"

BODYSPACE_FUZZ_STREAM_READER(bodyspace::io::ReadRewardValues(in, "fuzz/rewards.csv"))
