// A frame directory (io::ReadFrame): a small valid frame is written once; each input replaces
// one of its files, chosen by the first byte, with the rest of the input, so the files'
// agreement checks (sizes, types, organisation) are fuzzed as well as each decoder. The PNG
// decoders are also called on the bytes directly.
#include <filesystem>
#include <vector>

#include "io/frame_format.h"
#include "io/manifest.h"
#include "tests/fuzz/fuzz_util.h"

namespace fs = std::filesystem;
namespace io = bodyspace::io;

namespace {
constexpr int kWidth = 4, kHeight = 3;

// The files a frame directory may hold (depth_2.png is an optional second depth frame).
const char* const kFiles[] = {io::kFrameColorFile, io::kFrameDepthFile, io::kFrameCameraFile,
                              io::kFrameCloudFile, "depth_2.png",       "manifest.json"};

io::Frame SmallFrame() {
  io::Frame f;
  f.camera.width = kWidth;
  f.camera.height = kHeight;
  f.camera.fx = f.camera.fy = 5.0;
  f.camera.cx = 1.5;
  f.camera.cy = 1.0;
  f.color = cv::Mat(kHeight, kWidth, CV_8UC3, cv::Scalar(10, 200, 30));
  f.depth = cv::Mat(kHeight, kWidth, CV_32FC1, cv::Scalar(1.0));
  f.depth.at<float>(0, 0) = 0.0f;
  f.cloud = io::Points3::Constant(kWidth * kHeight, 3, 0.5);
  f.cloud.row(0).setConstant(std::numeric_limits<double>::quiet_NaN());
  return f;
}

// The pristine files, kept in memory and written back after every input.
std::vector<std::pair<fs::path, std::string>> Pristine(const fs::path& dir) {
  io::WriteFrameFiles(dir, SmallFrame());
  std::vector<std::pair<fs::path, std::string>> files;
  for (const auto& entry : fs::directory_iterator(dir)) {
    std::ifstream in(entry.path(), std::ios::binary);
    files.emplace_back(entry.path(), std::string(std::istreambuf_iterator<char>(in), {}));
  }
  return files;
}
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  bodyspace::fuzz::Quiet();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const fs::path dir = bodyspace::fuzz::ScratchDir() / "frame";
  static const auto pristine = [] {
    fs::create_directories(dir);
    return Pristine(dir);
  }();
  if (size == 0) return 0;
  const std::string body = bodyspace::fuzz::AsString(data + 1, size - 1);
  const fs::path replaced = dir / kFiles[data[0] % std::size(kFiles)];

  const std::vector<unsigned char> bytes(body.begin(), body.end());
  bodyspace::fuzz::ExpectOnlyError([&] { io::DecodeDepthPng(bytes, "fuzz/depth.png"); });
  bodyspace::fuzz::ExpectOnlyError(
      [&] { io::DecodeColorPng(bytes, "fuzz/color.png", kWidth, kHeight); });

  bodyspace::fuzz::WriteBytes(replaced, body);
  bodyspace::fuzz::ExpectOnlyError([&] { io::ReadFrame(dir, {.verify_manifest = false}); });
  std::error_code ec;
  fs::remove(dir / "depth_2.png", ec);
  fs::remove(dir / "manifest.json", ec);
  for (const auto& [path, content] : pristine) bodyspace::fuzz::WriteBytes(path, content);
  return 0;
}
