#include "io/frame_format.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "io/atomic_file.h"
#include "io/error.h"
#include "io/isa_world.h"
#include "io/json_fields.h"
#include "io/manifest.h"
#include "io/pcd_baseline.h"
#include "io/point_cloud.h"

namespace bodyspace::io {
namespace fs = std::filesystem;
using nlohmann::json;

double RoundToDepthUnit(double depth_m) {
  return std::round(depth_m * kDepthUnitsPerMetre) / kDepthUnitsPerMetre;
}

json CameraToJson(const CameraDescription& c) {
  json rot = json::array();
  const Eigen::Matrix3d r = c.world_from_camera.linear();
  for (int i = 0; i < 3; ++i) rot.push_back({r(i, 0), r(i, 1), r(i, 2)});
  const Eigen::Vector3d t = c.world_from_camera.translation();
  return {{"format", kCameraFormat},
          {"convention", "opencv: x right, y down, z forward; metres"},
          {"width", c.width},
          {"height", c.height},
          {"fx", c.fx},
          {"fy", c.fy},
          {"cx", c.cx},
          {"cy", c.cy},
          {"depth_unit_m", 1.0 / kDepthUnitsPerMetre},
          {"world_from_camera", {{"position", {t.x(), t.y(), t.z()}}, {"rotation", rot}}}};
}

CameraDescription CameraFromJson(const json& j, const std::string& source) {
  JsonFields f(j, source);
  f.RequireFormat(kCameraFormat);
  CameraDescription c;
  c.width = f.Int("width");
  c.height = f.Int("height");
  if (c.width <= 0 || c.width > 100000) f.Fail("width", "must be in 1..100000");
  if (c.height <= 0 || c.height > 100000) f.Fail("height", "must be in 1..100000");
  c.fx = f.NumberIn("fx", 1.0, 1e5);
  c.fy = f.NumberIn("fy", 1.0, 1e5);
  c.cx = f.NumberIn("cx", 0.0, c.width);
  c.cy = f.NumberIn("cy", 0.0, c.height);
  if (f.Has("depth_unit_m")) {
    const double unit = f.Number("depth_unit_m");
    if (std::abs(unit * kDepthUnitsPerMetre - 1.0) > 1e-9) {
      f.Fail("depth_unit_m", "must be " + std::to_string(1.0 / kDepthUnitsPerMetre) +
                                 " (5000 units = 1 m), got " + std::to_string(unit));
    }
  }
  const JsonFields pose = f.Child("world_from_camera");
  c.world_from_camera.translation() = pose.Vector("position", 3);
  const json& rot = pose.raw().contains("rotation") ? pose.raw().at("rotation") : json();
  if (!rot.is_array() || rot.size() != 3) pose.Fail("rotation", "expected 3 rows of 3 numbers");
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i) {
    if (!rot[i].is_array() || rot[i].size() != 3) {
      pose.Fail("rotation", "expected 3 rows of 3 numbers");
    }
    for (int k = 0; k < 3; ++k) {
      if (!rot[i][k].is_number()) pose.Fail("rotation", "non-numeric entry");
      r(i, k) = rot[i][k].get<double>();
      if (!std::isfinite(r(i, k))) pose.Fail("rotation", "non-finite entry");
    }
  }
  if ((r.transpose() * r - Eigen::Matrix3d::Identity()).norm() > 1e-6 || r.determinant() < 0) {
    pose.Fail("rotation", "not a rotation matrix (orthonormal, determinant +1)");
  }
  c.world_from_camera.linear() = r;
  return c;
}

CameraDescription ReadCamera(std::istream& in, const std::string& source) {
  std::ostringstream s;
  s << in.rdbuf();
  return CameraFromJson(ParseJson(s.str(), source), source);
}

void WriteCamera(std::ostream& out, const CameraDescription& camera) {
  out << CameraToJson(camera).dump(2) << "\n";
}

namespace {

std::vector<unsigned char> Slurp(std::istream& in) {
  return std::vector<unsigned char>(std::istreambuf_iterator<char>(in), {});
}

void RequireSize(const cv::Mat& m, const std::string& source, const std::string& what,
                 int expected_width, int expected_height) {
  if (expected_width <= 0) return;
  Require(m.cols == expected_width && m.rows == expected_height, source,
          what + " is " + std::to_string(m.cols) + " x " + std::to_string(m.rows) +
              ", camera.json says " + std::to_string(expected_width) + " x " +
              std::to_string(expected_height));
}

// OpenCV decodes whatever format the bytes hold (JPEG, TIFF, OpenEXR, ...) and allocates what
// their header announces; a frame's images are PNGs of the camera's size, so the signature and
// the size in the PNG's IHDR are checked before anything is decoded.
cv::Mat DecodePng(const std::vector<unsigned char>& bytes, const std::string& source,
                  const std::string& what, int expected_width, int expected_height) {
  static constexpr unsigned char kSignature[] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n',
                                                 0,    0,   0,   13,  'I',  'H',  'D',  'R'};
  Require(
      bytes.size() >= 24 && std::equal(std::begin(kSignature), std::end(kSignature), bytes.begin()),
      source, "not a readable image (expected a " + what + " PNG)");
  const auto be32 = [&](int at) {
    return std::uint32_t{bytes[at]} << 24 | std::uint32_t{bytes[at + 1]} << 16 |
           std::uint32_t{bytes[at + 2]} << 8 | std::uint32_t{bytes[at + 3]};
  };
  const std::uint32_t width = be32(16), height = be32(20);
  if (expected_width > 0) {
    Require(width == static_cast<std::uint32_t>(expected_width) &&
                height == static_cast<std::uint32_t>(expected_height),
            source,
            what + " image is " + std::to_string(width) + " x " + std::to_string(height) +
                ", camera.json says " + std::to_string(expected_width) + " x " +
                std::to_string(expected_height));
  }
  // A Kinect frame is 0.3 Mpx; 64 Mpx (a 1 GB decode at 16 bits and 4 channels) is no camera's.
  Require(std::uint64_t{width} * height <= (std::uint64_t{1} << 26), source,
          what + " PNG of " + std::to_string(width) + " x " + std::to_string(height) +
              " pixels: larger than any camera image");
  try {
    return cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    throw Error(source + ": not a readable image (" + e.msg + ")");
  }
}

std::string DescribeType(const cv::Mat& m) {
  const int depth = m.depth();
  const char* bits = depth == CV_8U    ? "8-bit"
                     : depth == CV_16U ? "16-bit"
                     : depth == CV_16S ? "16-bit signed"
                     : depth == CV_32F ? "32-bit float"
                                       : "other";
  return std::string(bits) + " with " + std::to_string(m.channels()) + " channel(s)";
}

}  // namespace

std::vector<unsigned char> EncodeDepthPng(const cv::Mat& depth_m, const std::string& source) {
  Require(depth_m.type() == CV_32FC1, source, "depth must be CV_32FC1 metres");
  cv::Mat units(depth_m.size(), CV_16UC1);
  for (int v = 0; v < depth_m.rows; ++v) {
    const float* in = depth_m.ptr<float>(v);
    std::uint16_t* out = units.ptr<std::uint16_t>(v);
    for (int u = 0; u < depth_m.cols; ++u) {
      const double z = in[u];
      // No data stays 0; depths beyond the PNG's range cannot be stored and become no data too.
      const bool valid = std::isfinite(z) && z > 0.0 && z <= kMaxPngDepth;
      out[u] = valid ? static_cast<std::uint16_t>(std::lround(z * kDepthUnitsPerMetre)) : 0;
    }
  }
  std::vector<unsigned char> bytes;
  Require(cv::imencode(".png", units, bytes), source, "OpenCV could not encode the depth PNG");
  return bytes;
}

cv::Mat DecodeDepthPng(const std::vector<unsigned char>& bytes, const std::string& source,
                       int expected_width, int expected_height) {
  Require(!bytes.empty(), source, "empty file, expected a 16-bit depth PNG");
  const cv::Mat raw = DecodePng(bytes, source, "depth", expected_width, expected_height);
  Require(!raw.empty(), source, "not a readable image (expected a 16-bit depth PNG)");
  Require(raw.type() == CV_16UC1, source,
          "depth PNG must be 16-bit with 1 channel (5000 units = 1 m), got " + DescribeType(raw));
  RequireSize(raw, source, "depth image", expected_width, expected_height);
  cv::Mat depth;
  raw.convertTo(depth, CV_32FC1, 1.0 / kDepthUnitsPerMetre);
  return depth;
}

cv::Mat ReadDepthPng(std::istream& in, const std::string& source, int expected_width,
                     int expected_height) {
  return DecodeDepthPng(Slurp(in), source, expected_width, expected_height);
}

std::vector<unsigned char> EncodeColorPng(const cv::Mat& color_bgr, const std::string& source) {
  Require(color_bgr.type() == CV_8UC3, source, "colour image must be CV_8UC3");
  std::vector<unsigned char> bytes;
  Require(cv::imencode(".png", color_bgr, bytes), source, "OpenCV could not encode the PNG");
  return bytes;
}

cv::Mat DecodeColorPng(const std::vector<unsigned char>& bytes, const std::string& source,
                       int expected_width, int expected_height) {
  Require(!bytes.empty(), source, "empty file, expected a colour PNG");
  const cv::Mat img = DecodePng(bytes, source, "colour", expected_width, expected_height);
  Require(!img.empty(), source, "not a readable image (expected a colour PNG)");
  Require(img.type() == CV_8UC3, source,
          "colour image must be 8-bit with 3 channels, got " + DescribeType(img));
  RequireSize(img, source, "colour image", expected_width, expected_height);
  return img;
}

cv::Mat ReadColorPng(std::istream& in, const std::string& source, int expected_width,
                     int expected_height) {
  return DecodeColorPng(Slurp(in), source, expected_width, expected_height);
}

void WritePng(const std::string& path, const cv::Mat& image) {
  Require(!image.empty() && image.depth() == CV_8U, path, "PNG figures must be 8-bit images");
  std::vector<unsigned char> bytes;
  Require(cv::imencode(".png", image, bytes), path, "OpenCV could not encode the PNG");
  WriteFileAtomic(path,
                  std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

void WriteOrganisedPcd(const std::string& path, const Points3& points, int width, int height) {
  Require(width > 0 && height > 0 &&
              points.rows() == static_cast<Eigen::Index>(width) * static_cast<Eigen::Index>(height),
          path,
          "organised cloud needs width * height = " + std::to_string(width) + " * " +
              std::to_string(height) + " points, got " + std::to_string(points.rows()));
  CheckIsaFirewall();
  std::vector<float> xyz(3 * static_cast<std::size_t>(points.rows()));
  bool dense = true;
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    float* p = &xyz[3 * static_cast<std::size_t>(i)];
    for (int j = 0; j < 3; ++j) p[j] = static_cast<float>(points(i, j));
    dense = dense && std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
  }
  WriteFileAtomicVia(path, [&](const fs::path& tmp) {
    if (baseline::WritePcdXyz(tmp.string(), xyz, static_cast<std::uint32_t>(width),
                              static_cast<std::uint32_t>(height),
                              dense) != baseline::PcdStatus::kOk) {
      throw Error(path + ": PCL could not write the point cloud");
    }
  });
}

Points3 ReadOrganisedPcd(const std::string& path, int width, int height) {
  std::error_code ec;
  Require(fs::exists(path, ec), path, "no such file");
  Require(fs::file_size(path, ec) > 0, path, "empty file, expected an organised PCD");
  CheckIsaFirewall();
  baseline::PcdCloud cloud;
  const baseline::PcdStatus status = baseline::ReadPcdXyz(path, width, height, &cloud);
  ThrowPcdStatus(path, status, cloud.problem);
  const std::size_t size = cloud.xyz.size() / 3;
  Require(size == static_cast<std::size_t>(width) * static_cast<std::size_t>(height), path,
          "PCD holds " + std::to_string(size) + " points, its header promises " +
              std::to_string(width * height));
  Points3 out(static_cast<Eigen::Index>(size), 3);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t i = 0; i < size; ++i) {
    const float x = cloud.xyz[3 * i], y = cloud.xyz[3 * i + 1], z = cloud.xyz[3 * i + 2];
    const auto row = static_cast<Eigen::Index>(i);
    if (std::isfinite(x) && std::isfinite(y) && std::isfinite(z)) {
      Require(std::abs(x) <= 100.0f && std::abs(y) <= 100.0f && std::abs(z) <= 100.0f, path,
              "point " + std::to_string(i) + " is more than 100 m away (units must be metres)");
      out.row(row) << x, y, z;
    } else {
      out.row(row).setConstant(nan);
    }
  }
  return out;
}

std::string FrameDepthFile(int k) {
  return k <= 1 ? std::string(kFrameDepthFile) : "depth_" + std::to_string(k) + ".png";
}

void ValidateFrame(const Frame& frame, const std::string& source) {
  // The camera goes through the reader's checks by a JSON round trip, so both paths agree.
  CameraFromJson(CameraToJson(frame.camera), source + " (camera)");
  const int w = frame.camera.width, h = frame.camera.height;
  Require(frame.depth.type() == CV_32FC1, source, "depth must be CV_32FC1 metres");
  Require(frame.depth.cols == w && frame.depth.rows == h, source,
          "depth image size differs from the camera's");
  for (std::size_t k = 0; k < frame.more_depths.size(); ++k) {
    const cv::Mat& d = frame.more_depths[k];
    Require(
        d.type() == CV_32FC1 && d.cols == w && d.rows == h, source,
        FrameDepthFile(static_cast<int>(k) + 2) + ": must be CV_32FC1 metres of the camera's size");
  }
  Require(frame.color.type() == CV_8UC3, source, "colour image must be CV_8UC3");
  Require(frame.color.cols == w && frame.color.rows == h, source,
          "colour image size differs from the camera's");
  if (frame.cloud.rows() > 0) {
    Require(frame.cloud.rows() == static_cast<Eigen::Index>(w) * h, source,
            "cloud must hold width * height points");
  }
}

void WriteFrameFiles(const fs::path& dir, const Frame& frame) {
  ValidateFrame(frame, dir.string());
  Require(frame.cloud.rows() > 0, dir.string(), "frame has no cloud to write");
  WriteFileAtomic(dir / kFrameCameraFile, CameraToJson(frame.camera).dump(2) + "\n");
  const auto depth = EncodeDepthPng(frame.depth, (dir / kFrameDepthFile).string());
  WriteFileAtomic(dir / kFrameDepthFile,
                  std::string_view(reinterpret_cast<const char*>(depth.data()), depth.size()));
  for (std::size_t k = 0; k < frame.more_depths.size(); ++k) {
    const fs::path path = dir / FrameDepthFile(static_cast<int>(k) + 2);
    const auto more = EncodeDepthPng(frame.more_depths[k], path.string());
    WriteFileAtomic(path,
                    std::string_view(reinterpret_cast<const char*>(more.data()), more.size()));
  }
  const auto color = EncodeColorPng(frame.color, (dir / kFrameColorFile).string());
  WriteFileAtomic(dir / kFrameColorFile,
                  std::string_view(reinterpret_cast<const char*>(color.data()), color.size()));
  WriteOrganisedPcd((dir / kFrameCloudFile).string(), frame.cloud, frame.camera.width,
                    frame.camera.height);
}

namespace {

std::vector<unsigned char> ReadBytes(const fs::path& path) {
  std::error_code ec;
  Require(fs::exists(path, ec), path.string(),
          "missing (a frame needs " + std::string(kFrameColorFile) + ", " + kFrameDepthFile + ", " +
              kFrameCameraFile + " and " + kFrameCloudFile + ")");
  const std::string s = ReadFile(path);
  return std::vector<unsigned char>(s.begin(), s.end());
}

}  // namespace

Frame ReadFrame(const fs::path& dir, const ReadFrameOptions& options) {
  std::error_code ec;
  Require(fs::is_directory(dir, ec), dir.string(), "not a frame directory");
  if (options.verify_manifest) ReadAndVerifyArtifact(dir, kFrameKind);
  Frame frame;
  const fs::path camera_path = dir / kFrameCameraFile;
  Require(fs::exists(camera_path, ec), camera_path.string(),
          "missing: the frame's intrinsics and extrinsics are needed to use its depth");
  frame.camera = CameraFromJson(ReadJsonFile(camera_path.string()), camera_path.string());
  const int w = frame.camera.width, h = frame.camera.height;
  const fs::path depth_path = dir / kFrameDepthFile;
  frame.depth = DecodeDepthPng(ReadBytes(depth_path), depth_path.string(), w, h);
  // Further depth frames: depth_2.png .. depth_N.png, numbered without gaps.
  int last = 1;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("depth_", 0) != 0 || name.size() <= 10 || name.substr(name.size() - 4) != ".png")
      continue;
    const std::string digits = name.substr(6, name.size() - 10);
    Require(
        !digits.empty() && digits.size() < 4 &&
            std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }),
        e.path().string(), "a further depth frame must be named depth_<k>.png, k = 2..999");
    const int k = std::stoi(digits);
    Require(k >= 2 && FrameDepthFile(k) == name, e.path().string(),
            "a further depth frame must be named depth_<k>.png, k = 2..999");
    last = std::max(last, k);
  }
  for (int k = 2; k <= last; ++k) {
    const fs::path path = dir / FrameDepthFile(k);
    Require(fs::exists(path, ec), path.string(),
            "missing: depth frames are numbered without gaps up to " + FrameDepthFile(last));
    frame.more_depths.push_back(DecodeDepthPng(ReadBytes(path), path.string(), w, h));
  }
  const fs::path color_path = dir / kFrameColorFile;
  frame.color = DecodeColorPng(ReadBytes(color_path), color_path.string(), w, h);
  if (options.read_cloud) {
    frame.cloud = ReadOrganisedPcd((dir / kFrameCloudFile).string(), w, h);
  }
  return frame;
}

}  // namespace bodyspace::io
