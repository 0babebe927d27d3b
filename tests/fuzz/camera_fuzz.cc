// A frame's camera.json (bodyspace.camera/1).
#include "io/frame_format.h"
#include "tests/fuzz/fuzz_util.h"

BODYSPACE_FUZZ_STREAM_READER(bodyspace::io::ReadCamera(in, "fuzz/camera.json"))
