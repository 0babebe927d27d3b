#pragma once

// io's side of the ISA firewall (io/isa_world.h): PCD files through PCL, compiled at baseline
// x86-64 into bodyspace_io_baseline. Plain buffers only: points are x, y, z float triples in a
// std::vector (one allocator in both worlds), never Eigen types.

#include <cstdint>
#include <string>
#include <vector>

#include "io/isa_world.h"

namespace bodyspace::io::baseline {

enum class PcdStatus : std::int32_t {
  kOk = 0,
  kBadHeader,    // not a readable PCD file
  kNoXyz,        // lacks x, y, z fields
  kBadData,      // truncated or malformed
  kWriteFailed,  // PCL could not write
};

struct PcdCloud {
  std::vector<float> xyz;  // 3 per point
  std::uint32_t width = 0, height = 0;
  std::string problem;  // what is wrong, when the status is not kOk (without the path)
};

// Reads the header and checks it before PCL touches the data: PCL alone throws
// std::out_of_range on some broken FIELDS lines, indexes an empty cloud (undefined behaviour)
// when the header announces no points, copies past its buffer when SIZE, TYPE and COUNT
// disagree, and allocates whatever the header announces before it reads a point. Then the
// points; stops at the first failure. An expected width and height (> 0) are checked against
// the header before the data is read.
BODYSPACE_BASELINE_API PcdStatus ReadPcdXyz(const std::string& path, std::int32_t expected_width,
                                            std::int32_t expected_height, PcdCloud* cloud);
// PCL's three encodings of the DATA line. Our writers use binary; the others are for tests and
// fuzz seeds, which may not include PCL themselves.
enum class PcdEncoding : std::int32_t { kBinary = 0, kAscii, kBinaryCompressed };

// PCD of `xyz.size() / 3` points as a width x height cloud.
BODYSPACE_BASELINE_API PcdStatus WritePcdXyz(const std::string& path, const std::vector<float>& xyz,
                                             std::uint32_t width, std::uint32_t height, bool dense,
                                             PcdEncoding encoding = PcdEncoding::kBinary);

// The world this library was compiled in; `interface_bytes` covers PcdCloud.
BODYSPACE_BASELINE_API IsaWorld World();
inline constexpr std::size_t kInterfaceBytes = sizeof(PcdCloud) + sizeof(PcdStatus);

// For the firewall's test: buffers that cross the boundary both ways. Allocates `n` floats
// i * scale in this world (the caller frees them in its own) ...
BODYSPACE_BASELINE_API std::vector<float> AllocateRamp(std::size_t n, float scale);
// ... and sums and frees a buffer the caller allocated, here.
BODYSPACE_BASELINE_API double SumAndRelease(std::vector<float>&& buffer);
// Writes i * scale into a buffer the caller owns (an Eigen matrix's storage, say).
BODYSPACE_BASELINE_API void FillRamp(float* out, std::size_t n, float scale);

}  // namespace bodyspace::io::baseline
