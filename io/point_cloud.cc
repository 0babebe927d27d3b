#include "io/point_cloud.h"

#include <cmath>
#include <filesystem>

#include "io/atomic_file.h"
#include "io/error.h"
#include "io/isa_world.h"
#include "io/pcd_baseline.h"

namespace bodyspace::io {

void WritePcd(const std::string& path, const Points3& points) {
  CheckIsaFirewall();
  std::vector<float> xyz(3 * static_cast<std::size_t>(points.rows()));
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    for (int j = 0; j < 3; ++j)
      xyz[3 * static_cast<std::size_t>(i) + j] = static_cast<float>(points(i, j));
  }
  WriteFileAtomicVia(path, [&](const std::filesystem::path& tmp) {
    if (baseline::WritePcdXyz(tmp.string(), xyz, static_cast<std::uint32_t>(points.rows()), 1,
                              true) != baseline::PcdStatus::kOk) {
      throw Error(path + ": PCL could not write the point cloud");
    }
  });
}

void ThrowPcdStatus(const std::string& path, baseline::PcdStatus status,
                    const std::string& problem) {
  if (status == baseline::PcdStatus::kOk) return;
  if (!problem.empty()) throw Error(path + ": " + problem);
  switch (status) {
    case baseline::PcdStatus::kOk:
      return;
    case baseline::PcdStatus::kBadHeader:
      throw Error(path + ": not a readable PCD file (bad header)");
    case baseline::PcdStatus::kNoXyz:
      throw Error(path + ": PCD lacks x, y, z fields");
    case baseline::PcdStatus::kBadData:
      throw Error(path + ": PCD data is truncated or malformed");
    case baseline::PcdStatus::kWriteFailed:
      throw Error(path + ": PCL could not write the point cloud");
  }
  throw Error(path + ": PCL failed");
}

Points3 ReadPcd(const std::string& path, bool drop_non_finite) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw Error(path + ": no such file");
  if (std::filesystem::file_size(path, ec) == 0) throw Error(path + ": empty file, expected PCD");
  CheckIsaFirewall();
  baseline::PcdCloud cloud;
  const baseline::PcdStatus status = baseline::ReadPcdXyz(path, 0, 0, &cloud);
  ThrowPcdStatus(path, status, cloud.problem);
  const std::size_t size = cloud.xyz.size() / 3;
  if (size == 0) throw Error(path + ": point cloud is empty");
  Points3 out(static_cast<Eigen::Index>(size), 3);
  Eigen::Index n = 0;
  for (std::size_t i = 0; i < size; ++i) {
    const float x = cloud.xyz[3 * i], y = cloud.xyz[3 * i + 1], z = cloud.xyz[3 * i + 2];
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
      if (drop_non_finite) continue;
      throw Error(path + ": point " + std::to_string(i) + " is NaN or infinite");
    }
    if (std::abs(x) > 100.0f || std::abs(y) > 100.0f || std::abs(z) > 100.0f) {
      throw Error(path + ": point " + std::to_string(i) +
                  " is more than 100 m away (units must be metres)");
    }
    out.row(n++) << x, y, z;
  }
  if (n == 0) throw Error(path + ": point cloud has no finite points");
  out.conservativeResize(n, 3);
  return out;
}

}  // namespace bodyspace::io
