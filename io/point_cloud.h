#pragma once

#include <Eigen/Core>
#include <string>

namespace bodyspace::io {

// N x 3 points in metres.
using Points3 = Eigen::Matrix<double, Eigen::Dynamic, 3>;

// Binary PCD (PCL) of x, y, z as float32, written atomically.
void WritePcd(const std::string& path, const Points3& points);
// Reads any PCD with x, y, z fields through PCL; rejects a missing or empty cloud and non-finite
// points (unless `drop_non_finite`, for organised camera clouds), naming the file.
Points3 ReadPcd(const std::string& path, bool drop_non_finite = false);

}  // namespace bodyspace::io
