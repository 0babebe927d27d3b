#include "io/pcd_baseline.h"

#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>
#include <algorithm>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numeric>
#include <sstream>
#include <utility>
#include <vector>

namespace bodyspace::io::baseline {

// Debian's PCL is built for baseline x86-64, where Eigen allocates with plain malloc and free;
// this library shares PCL's heap blocks, so it must be compiled the same way (CMakeLists.txt).
static_assert(EIGEN_MAX_ALIGN_BYTES <= 16 && EIGEN_MALLOC_ALREADY_ALIGNED,
              "io's baseline library must allocate like Debian's PCL (baseline x86-64)");

namespace {

// Thrown inside this file only and turned into a PcdStatus and its message at the boundary. Not a
// std::exception, so the handlers below that turn PCL's exceptions into a status pass it on.
struct PcdProblem {
  PcdStatus status;
  std::string message;
};

// PCL's readHeader allocates POINTS x (the SIZEs times the COUNTs) bytes as it parses, so these
// are read here first and held to what a file of this size could hold: at most 100 bytes of
// points a byte of file (LZF, DATA binary_compressed, shrinks a point about that much at best).
void CheckPcdHeaderCounts(const std::string& path, std::uintmax_t file_bytes) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  std::uint64_t points = 0, width = 1, height = 1, step = 0;
  std::vector<std::uint64_t> sizes, counts;
  const auto numbers = [](std::istringstream& words) {
    std::vector<std::uint64_t> v;
    std::string w;
    while (words >> w) {
      // PCL reads these with operator>> into int: beyond int's range, or negative, they wrap to
      // huge unsigned counts, so they count as huge here.
      std::int64_t x = 0;
      const auto [ptr, ec] = std::from_chars(w.data(), w.data() + w.size(), x);
      const bool huge = ec == std::errc::result_out_of_range || (ec == std::errc() && x < 0) ||
                        x > std::numeric_limits<std::int32_t>::max();
      v.push_back(huge ? std::uint64_t{1} << 32 : static_cast<std::uint64_t>(x));
    }
    return v;
  };
  const auto point_step = [&] {
    std::uint64_t bytes = 0;
    for (std::size_t i = 0; i < sizes.size(); ++i) {
      bytes += std::min<std::uint64_t>(sizes[i], 1u << 16) *
               std::min<std::uint64_t>(i < counts.size() ? counts[i] : 1, 1u << 24);
    }
    return bytes;
  };
  // PCL reads header lines up to DATA however many comments precede it, and a keyword given
  // twice counts twice: each POINTS line resizes the data buffer to POINTS x the point size of
  // the moment, so the largest of each is what PCL may allocate, not the last.
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::string key;
    words >> key;
    const std::vector<std::uint64_t> v = numbers(words);
    // PCL takes a keyword by its prefix ("POINTS4444" is a POINTS line).
    const auto is = [&](const char* k) { return key.rfind(k, 0) == 0; };
    if (is("POINTS") && !v.empty()) points = std::max(points, v[0]);
    if (is("WIDTH") && !v.empty()) width = std::max(width, v[0]);
    if (is("HEIGHT") && !v.empty()) height = std::max(height, v[0]);
    if (is("SIZE")) sizes = v;
    if (is("COUNT")) counts = v;
    step = std::max(step, point_step());
    if (is("DATA")) break;
  }
  const std::uint64_t announced = std::max(
      points, std::min<std::uint64_t>(width, 1u << 31) * std::min<std::uint64_t>(height, 1u << 31));
  const std::uint64_t limit = 100 * std::uint64_t{file_bytes};
  if (announced > limit || (step > 0 && announced > limit / step)) {
    throw PcdProblem{PcdStatus::kBadHeader,
                     "header promises " + std::to_string(announced) + " points of " +
                         std::to_string(step) +
                         " bytes, more than the file can hold (truncated or malformed)"};
  }
}

pcl::PointCloud<pcl::PointXYZ> ReadGuarded(const std::string& path, std::int32_t expected_width,
                                           std::int32_t expected_height) {
  std::error_code ec;
  const std::uintmax_t file_bytes = std::filesystem::file_size(path, ec);
  if (ec || file_bytes == 0) throw PcdProblem{PcdStatus::kBadHeader, "empty or unreadable file"};
  CheckPcdHeaderCounts(path, file_bytes);
  pcl::PCLPointCloud2 header;
  pcl::PCDReader reader;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0, data_type = 0;
  unsigned int data_start = 0;
  try {
    if (reader.readHeader(path, header, origin, orientation, version, data_type, data_start) != 0) {
      throw PcdProblem{PcdStatus::kBadHeader, "not a readable PCD file (bad header)"};
    }
  } catch (const std::exception& e) {
    throw PcdProblem{PcdStatus::kBadHeader,
                     std::string("not a readable PCD file (bad header: ") + e.what() + ")"};
  }
  bool has_x = false, has_y = false, has_z = false;
  for (const auto& f : header.fields) {
    has_x = has_x || f.name == "x";
    has_y = has_y || f.name == "y";
    has_z = has_z || f.name == "z";
  }
  if (!(has_x && has_y && has_z)) throw PcdProblem{PcdStatus::kNoXyz, "PCD lacks x, y, z fields"};
  // PCL's conversion to x, y, z floats trusts the header's layout (it copies point_step bytes
  // a point, reading past the data when SIZE, TYPE and COUNT disagree), so the layout is checked
  // here: known types of their own size, x, y, z single float32 values, the sizes summing to a
  // point.
  std::uint64_t layout = 0;
  for (const auto& f : header.fields) {
    static constexpr int kTypeBytes[] = {0, 1, 1, 2, 2, 4, 4, 4, 8};  // PCLPointField::INT8..
    const bool known = f.datatype >= 1 && f.datatype <= 8;
    if (!known || f.count < 1) {
      throw PcdProblem{PcdStatus::kBadData,
                       "PCD field \"" + f.name + "\" has no known TYPE and SIZE or COUNT"};
    }
    if ((f.name == "x" || f.name == "y" || f.name == "z") &&
        (f.datatype != pcl::PCLPointField::FLOAT32 || f.count != 1)) {
      throw PcdProblem{PcdStatus::kBadData,
                       "PCD field " + f.name + " must be one 4-byte float (TYPE F, SIZE 4)"};
    }
    if (f.offset != layout) {
      throw PcdProblem{PcdStatus::kBadData,
                       "PCD field \"" + f.name + "\": SIZE and COUNT disagree with the layout"};
    }
    layout += std::uint64_t{f.count} * kTypeBytes[f.datatype];
  }
  if (layout != header.point_step) {
    throw PcdProblem{PcdStatus::kBadData, "PCD fields take " + std::to_string(layout) +
                                              " bytes a point, the header " +
                                              std::to_string(header.point_step)};
  }
  if (expected_width > 0 && (static_cast<std::int64_t>(header.width) != expected_width ||
                             static_cast<std::int64_t>(header.height) != expected_height)) {
    throw PcdProblem{PcdStatus::kBadData,
                     "organised cloud must be " + std::to_string(expected_width) + " x " +
                         std::to_string(expected_height) + " (the camera's image), got " +
                         std::to_string(header.width) + " x " + std::to_string(header.height)};
  }
  const std::uint64_t points = std::uint64_t{header.width} * header.height;
  if (points == 0) throw PcdProblem{PcdStatus::kBadData, "point cloud is empty"};
  // POINTS sized the data buffer, WIDTH x HEIGHT is what PCL's conversion copies out of it.
  if (header.data.size() != points * header.point_step ||
      header.row_step != std::uint64_t{header.point_step} * header.width) {
    throw PcdProblem{
        PcdStatus::kBadData,
        "PCD header: POINTS " +
            std::to_string(header.data.size() / std::max<std::uint32_t>(header.point_step, 1)) +
            " disagrees with WIDTH x HEIGHT " + std::to_string(header.width) + " x " +
            std::to_string(header.height)};
  }
  // What the file can hold: binary data point_step bytes a point, ASCII at least two characters
  // a value, LZF-compressed data (DATA binary_compressed) at most about 100 times its size.
  const std::uint64_t bytes = file_bytes > data_start ? file_bytes - data_start : 0;
  const std::uint64_t step = std::max<std::uint64_t>(header.point_step, 1);
  const std::uint64_t capacity = data_type == 0   ? (bytes + 1) / (2 * header.fields.size())
                                 : data_type == 1 ? bytes / step
                                                  : 100 * bytes / step;
  if (points > capacity) {
    throw PcdProblem{PcdStatus::kBadData,
                     "header promises " + std::to_string(points) +
                         " points, more than the file can hold (truncated or malformed)"};
  }
  if (data_type == 2) {
    // DATA binary_compressed starts with the compressed and the uncompressed size (uint32, little
    // endian); PCL allocates the second before it compares it with the header's points.
    unsigned char sizes[8] = {};
    std::ifstream in(path, std::ios::binary);
    in.seekg(data_start);
    in.read(reinterpret_cast<char*>(sizes), sizeof(sizes));
    const auto le32 = [&](int at) {
      return std::uint64_t{sizes[at]} | std::uint64_t{sizes[at + 1]} << 8 |
             std::uint64_t{sizes[at + 2]} << 16 | std::uint64_t{sizes[at + 3]} << 24;
    };
    if (!in || le32(0) + 8 > bytes || le32(4) != points * header.point_step) {
      throw PcdProblem{PcdStatus::kBadData,
                       "compressed PCD data: sizes " + std::to_string(le32(0)) + " and " +
                           std::to_string(le32(4)) + " bytes do not match the file and its " +
                           std::to_string(points) + " points (truncated or malformed)"};
    }
  }
  pcl::PointCloud<pcl::PointXYZ> cloud;
  try {
    if (reader.read(path, cloud) != 0) {
      throw PcdProblem{PcdStatus::kBadData, "PCD data is truncated or malformed"};
    }
  } catch (const std::exception& e) {
    throw PcdProblem{PcdStatus::kBadData,
                     std::string("PCD data is truncated or malformed (") + e.what() + ")"};
  }
  if (cloud.size() != points) {
    throw PcdProblem{PcdStatus::kBadData, "PCD holds " + std::to_string(cloud.size()) +
                                              " points, its header promises " +
                                              std::to_string(points)};
  }
  return cloud;
}

}  // namespace

PcdStatus ReadPcdXyz(const std::string& path, std::int32_t expected_width,
                     std::int32_t expected_height, PcdCloud* out) {
  // PCL prints its own complaints to stderr; the caller's Error is the one line users need.
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  out->xyz.clear();
  out->problem.clear();
  try {
    const pcl::PointCloud<pcl::PointXYZ> cloud = ReadGuarded(path, expected_width, expected_height);
    out->width = cloud.width;
    out->height = cloud.height;
    out->xyz.resize(3 * cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      out->xyz[3 * i] = cloud[i].x;
      out->xyz[3 * i + 1] = cloud[i].y;
      out->xyz[3 * i + 2] = cloud[i].z;
    }
    return PcdStatus::kOk;
  } catch (const PcdProblem& p) {
    out->problem = p.message;
    return p.status;
  } catch (const std::bad_alloc&) {
    out->problem = "PCD data is truncated or malformed (out of memory while reading it)";
    return PcdStatus::kBadData;
  }
}

PcdStatus WritePcdXyz(const std::string& path, const std::vector<float>& xyz, std::uint32_t width,
                      std::uint32_t height, bool dense, PcdEncoding encoding) {
  pcl::PointCloud<pcl::PointXYZ> cloud(width, height);
  for (std::size_t i = 0; i < cloud.size() && 3 * i + 2 < xyz.size(); ++i) {
    cloud[i] = pcl::PointXYZ(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
  }
  cloud.is_dense = dense;
  int status = -1;
  switch (encoding) {
    case PcdEncoding::kBinary:
      status = pcl::io::savePCDFileBinary(path, cloud);
      break;
    case PcdEncoding::kAscii:
      status = pcl::io::savePCDFileASCII(path, cloud);
      break;
    case PcdEncoding::kBinaryCompressed:
      status = pcl::io::savePCDFileBinaryCompressed(path, cloud);
      break;
  }
  return status == 0 ? PcdStatus::kOk : PcdStatus::kWriteFailed;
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
