#pragma once

#include <filesystem>
#include <istream>
#include <nlohmann/json.hpp>
#include <opencv2/core/mat.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "io/cell.h"
#include "io/point_cloud.h"

namespace bodyspace::io {

// An RGB-D frame as a directory (artifact kind "frame"):
//   color.png    8-bit, 3 channels, the registered colour image
//   depth.png    16-bit, 1 channel, depth along the camera's z axis, 5000 units = 1 m, 0 = no
//                data (the TUM RGB-D convention, so frames from public data sets read as is)
//   camera.json  bodyspace.camera/1: intrinsics and world_from_camera (OpenCV convention:
//                x right, y down, z forward)
//   cloud.pcd    organised (width x height) x, y, z in the world frame, NaN where no data
//   depth_2.png .. depth_N.png  optional: further depth frames of the same view, taken with
//                independent sensor noise (a Kinect gives 30 a second), numbered without gaps
//   manifest.json
inline constexpr const char* kCameraFormat = "bodyspace.camera/1";
inline constexpr const char* kFrameKind = "frame";
inline constexpr const char* kFrameColorFile = "color.png";
inline constexpr const char* kFrameDepthFile = "depth.png";
inline constexpr const char* kFrameCameraFile = "camera.json";
inline constexpr const char* kFrameCloudFile = "cloud.pcd";
inline constexpr double kDepthUnitsPerMetre = 5000.0;
// The farthest depth a 16-bit PNG holds (m).
inline constexpr double kMaxPngDepth = 65535.0 / kDepthUnitsPerMetre;

struct Frame {
  CameraDescription camera;
  cv::Mat color;  // CV_8UC3, BGR (OpenCV order), camera.height x camera.width
  cv::Mat depth;  // CV_32FC1, metres along the camera z axis; 0 where there is no data
  // Organised world-frame points, row v * width + u for pixel (u, v); NaN where no data.
  // Empty when the frame was read without its cloud.
  Points3 cloud;
  // Depth frames 2..N of the same view (same camera, independent noise), like `depth`.
  std::vector<cv::Mat> more_depths;

  int frames() const { return 1 + static_cast<int>(more_depths.size()); }
};

// The file of depth frame k (1-based): depth.png for k = 1, depth_<k>.png beyond.
std::string FrameDepthFile(int k);

// Depth in metres rounded to the PNG's unit (1/5000 m), the exact values a frame stores.
double RoundToDepthUnit(double depth_m);

// camera.json. The reader checks the format tag, positive sizes, focal lengths in (1, 1e5) px,
// principal point inside the image, finite numbers and an orthonormal right-handed rotation;
// errors name `source` and the field.
nlohmann::json CameraToJson(const CameraDescription& camera);
CameraDescription CameraFromJson(const nlohmann::json& j, const std::string& source);
CameraDescription ReadCamera(std::istream& in, const std::string& source);
void WriteCamera(std::ostream& out, const CameraDescription& camera);

// depth.png as encoded bytes. The decoder requires a 16-bit single-channel PNG of the expected
// size (when expected_width > 0) and returns CV_32FC1 metres.
std::vector<unsigned char> EncodeDepthPng(const cv::Mat& depth_m, const std::string& source);
cv::Mat DecodeDepthPng(const std::vector<unsigned char>& bytes, const std::string& source,
                       int expected_width = 0, int expected_height = 0);
cv::Mat ReadDepthPng(std::istream& in, const std::string& source, int expected_width = 0,
                     int expected_height = 0);
// color.png: 8-bit, 3 channels (BGR in memory), of the expected size when given.
std::vector<unsigned char> EncodeColorPng(const cv::Mat& color_bgr, const std::string& source);
cv::Mat DecodeColorPng(const std::vector<unsigned char>& bytes, const std::string& source,
                       int expected_width = 0, int expected_height = 0);
cv::Mat ReadColorPng(std::istream& in, const std::string& source, int expected_width = 0,
                     int expected_height = 0);

// Any 8-bit image (a figure, a debug overlay) as PNG, atomically; throws Error naming the path.
void WritePng(const std::string& path, const cv::Mat& image);

// The organised cloud.pcd: x, y, z float32, width x height, NaN for missing points.
void WriteOrganisedPcd(const std::string& path, const Points3& points, int width, int height);
// Requires x, y, z fields and the given organisation; non-finite points stay NaN.
Points3 ReadOrganisedPcd(const std::string& path, int width, int height);

// Checks a frame held in memory (sizes, types, finite camera, cloud organisation); throws
// Error naming `source`.
void ValidateFrame(const Frame& frame, const std::string& source);

// Writes the four frame files into `dir` (an ArtifactWriter's staging directory, usually), each
// atomically.
void WriteFrameFiles(const std::filesystem::path& dir, const Frame& frame);

struct ReadFrameOptions {
  bool verify_manifest = true;  // require manifest.json of kind "frame" and check its hashes
  bool read_cloud = true;       // also read cloud.pcd (the slowest file)
};
// Reads a frame directory and validates every file and their agreement: depth PNG type and
// size, colour PNG size, camera.json fields, the cloud's organisation. Errors name the file.
Frame ReadFrame(const std::filesystem::path& dir, const ReadFrameOptions& options = {});

}  // namespace bodyspace::io
