#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>

namespace bodyspace::io {

// N x 3 points in metres.
using Points3 = Eigen::Matrix<double, Eigen::Dynamic, 3>;

// Binary PCD (PCL) of x, y, z as float32, written atomically.
void WritePcd(const std::string& path, const Points3& points);
// Reads any PCD with x, y, z fields through PCL; rejects a missing or empty cloud and non-finite
// points (unless `drop_non_finite`, for organised camera clouds), naming the file.
Points3 ReadPcd(const std::string& path, bool drop_non_finite = false);

namespace baseline {
enum class PcdStatus : std::int32_t;
}
// Throws Error naming `path` and the `problem` unless `status` (of io/pcd_baseline.h, which reads
// PCD through PCL behind the ISA firewall) is kOk.
void ThrowPcdStatus(const std::string& path, baseline::PcdStatus status,
                    const std::string& problem = "");

}  // namespace bodyspace::io
