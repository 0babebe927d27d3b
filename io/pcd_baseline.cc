#include "io/pcd_baseline.h"

#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>
#include <numeric>
#include <utility>

namespace bodyspace::io::baseline {

// Debian's PCL is built for baseline x86-64, where Eigen allocates with plain malloc and free;
// this library shares PCL's heap blocks, so it must be compiled the same way (CMakeLists.txt).
static_assert(EIGEN_MAX_ALIGN_BYTES <= 16 && EIGEN_MALLOC_ALREADY_ALIGNED,
              "io's baseline library must allocate like Debian's PCL (baseline x86-64)");

PcdStatus ReadPcdXyz(const std::string& path, PcdCloud* out) {
  // PCL prints its own complaints to stderr; the caller's Error is the one line users need.
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  pcl::PCLPointCloud2 header;
  pcl::PCDReader reader;
  if (reader.readHeader(path, header) != 0) return PcdStatus::kBadHeader;
  bool has_x = false, has_y = false, has_z = false;
  for (const auto& f : header.fields) {
    has_x = has_x || f.name == "x";
    has_y = has_y || f.name == "y";
    has_z = has_z || f.name == "z";
  }
  if (!(has_x && has_y && has_z)) return PcdStatus::kNoXyz;
  out->width = header.width;
  out->height = header.height;
  pcl::PointCloud<pcl::PointXYZ> cloud;
  if (reader.read(path, cloud) != 0) return PcdStatus::kBadData;
  out->xyz.resize(3 * cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    out->xyz[3 * i] = cloud[i].x;
    out->xyz[3 * i + 1] = cloud[i].y;
    out->xyz[3 * i + 2] = cloud[i].z;
  }
  return PcdStatus::kOk;
}

PcdStatus WritePcdXyz(const std::string& path, const std::vector<float>& xyz, std::uint32_t width,
                      std::uint32_t height, bool dense) {
  pcl::PointCloud<pcl::PointXYZ> cloud(width, height);
  for (std::size_t i = 0; i < cloud.size() && 3 * i + 2 < xyz.size(); ++i) {
    cloud[i] = pcl::PointXYZ(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
  }
  cloud.is_dense = dense;
  return pcl::io::savePCDFileBinary(path, cloud) == 0 ? PcdStatus::kOk : PcdStatus::kWriteFailed;
}

IsaWorld World() { return BODYSPACE_THIS_ISA_WORLD("io baseline", kInterfaceBytes); }

std::vector<float> AllocateRamp(std::size_t n, float scale) {
  std::vector<float> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = static_cast<float>(i) * scale;
  return v;
}

double SumAndRelease(std::vector<float>&& buffer) {
  std::vector<float> mine = std::move(buffer);
  const double sum = std::accumulate(mine.begin(), mine.end(), 0.0);
  mine.clear();
  mine.shrink_to_fit();
  return sum;
}

void FillRamp(float* out, std::size_t n, float scale) {
  for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<float>(i) * scale;
}

}  // namespace bodyspace::io::baseline
