#include "io/point_cloud.h"

#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>
#include <filesystem>

#include "io/atomic_file.h"
#include "io/error.h"

namespace bodyspace::io {

void WritePcd(const std::string& path, const Points3& points) {
  pcl::PointCloud<pcl::PointXYZ> cloud;
  cloud.resize(static_cast<std::size_t>(points.rows()));
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    cloud[static_cast<std::size_t>(i)].getVector3fMap() = points.row(i).transpose().cast<float>();
  }
  cloud.width = static_cast<std::uint32_t>(points.rows());
  cloud.height = 1;
  cloud.is_dense = true;
  WriteFileAtomicVia(path, [&](const std::filesystem::path& tmp) {
    if (pcl::io::savePCDFileBinary(tmp.string(), cloud) != 0) {
      throw Error(path + ": PCL could not write the point cloud");
    }
  });
}

Points3 ReadPcd(const std::string& path, bool drop_non_finite) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw Error(path + ": no such file");
  if (std::filesystem::file_size(path, ec) == 0) throw Error(path + ": empty file, expected PCD");
  // PCL prints its own complaints to stderr; the Error thrown here is the one line users need.
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  pcl::PCLPointCloud2 blob;
  pcl::PCDReader reader;
  if (reader.readHeader(path, blob) != 0) throw Error(path + ": not a readable PCD file (bad header)");
  bool has_x = false, has_y = false, has_z = false;
  for (const auto& f : blob.fields) {
    has_x = has_x || f.name == "x";
    has_y = has_y || f.name == "y";
    has_z = has_z || f.name == "z";
  }
  if (!(has_x && has_y && has_z)) throw Error(path + ": PCD lacks x, y, z fields");
  pcl::PointCloud<pcl::PointXYZ> cloud;
  if (reader.read(path, cloud) != 0) throw Error(path + ": PCD data is truncated or malformed");
  if (cloud.empty()) throw Error(path + ": point cloud is empty");
  Points3 out(static_cast<Eigen::Index>(cloud.size()), 3);
  Eigen::Index n = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const auto& p = cloud[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
      if (drop_non_finite) continue;
      throw Error(path + ": point " + std::to_string(i) + " is NaN or infinite");
    }
    if (std::abs(p.x) > 100.0f || std::abs(p.y) > 100.0f || std::abs(p.z) > 100.0f) {
      throw Error(path + ": point " + std::to_string(i) +
                  " is more than 100 m away (units must be metres)");
    }
    out.row(n++) = p.getVector3fMap().cast<double>().transpose();
  }
  if (n == 0) throw Error(path + ": point cloud has no finite points");
  out.conservativeResize(n, 3);
  return out;
}

}  // namespace bodyspace::io
