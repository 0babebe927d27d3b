// body_model.txt (bodyspace.body-model/1).
#include "io/body_model_format.h"
#include "tests/fuzz/fuzz_util.h"

BODYSPACE_FUZZ_STREAM_READER(bodyspace::io::ReadBodyModel(in, "fuzz/body_model.txt"))
