// program.json (bodyspace.program/1): the reader and the validation it runs.
#include "io/program.h"
#include "tests/fuzz/fuzz_util.h"

BODYSPACE_FUZZ_STREAM_READER(bodyspace::io::ReadProgram(in, "fuzz/program.json"))
