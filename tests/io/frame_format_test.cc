#include "io/frame_format.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "io/error.h"
#include "io/manifest.h"
#include "tests/io/test_dir.h"

namespace bodyspace::io {
namespace {
using ::testing::HasSubstr;
namespace fs = std::filesystem;

CameraDescription SmallCamera() {
  CameraDescription c;
  c.width = 8;
  c.height = 6;
  c.fx = c.fy = 10.0;
  c.cx = 3.5;
  c.cy = 2.5;
  c.world_from_camera.linear() << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  c.world_from_camera.translation() = Eigen::Vector3d(0.15, 0.1, 0.95);
  return c;
}

Frame SmallFrame() {
  Frame f;
  f.camera = SmallCamera();
  f.depth = cv::Mat(6, 8, CV_32FC1, cv::Scalar(0.9f));
  f.depth.at<float>(1, 2) = 0.0f;  // no data
  f.depth.at<float>(2, 3) = 0.91234f;
  f.color = cv::Mat(6, 8, CV_8UC3, cv::Scalar(10, 20, 30));
  f.cloud = Points3::Constant(48, 3, 0.5);
  f.cloud.row(1 * 8 + 2).setConstant(std::numeric_limits<double>::quiet_NaN());
  return f;
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(FrameFormat, CameraRoundTripsAndValidates) {
  std::stringstream s;
  WriteCamera(s, SmallCamera());
  const CameraDescription c = ReadCamera(s, "camera.json");
  EXPECT_EQ(c.width, 8);
  EXPECT_DOUBLE_EQ(c.cx, 3.5);
  EXPECT_TRUE(c.world_from_camera.isApprox(SmallCamera().world_from_camera));

  nlohmann::json j = CameraToJson(SmallCamera());
  j.erase("world_from_camera");
  EXPECT_THAT(ErrorOf([&] { CameraFromJson(j, "camera.json"); }),
              HasSubstr("camera.json: world_from_camera"));
  j = CameraToJson(SmallCamera());
  j["world_from_camera"]["rotation"][0][0] = 2.0;
  EXPECT_THAT(ErrorOf([&] { CameraFromJson(j, "camera.json"); }), HasSubstr("not a rotation"));
  j = CameraToJson(SmallCamera());
  j["fx"] = -1.0;
  EXPECT_THAT(ErrorOf([&] { CameraFromJson(j, "camera.json"); }), HasSubstr("fx"));
  j = CameraToJson(SmallCamera());
  j["depth_unit_m"] = 0.001;
  EXPECT_THAT(ErrorOf([&] { CameraFromJson(j, "camera.json"); }), HasSubstr("5000 units = 1 m"));
  j = CameraToJson(SmallCamera());
  j["format"] = "bodyspace.camera/0";
  EXPECT_THAT(ErrorOf([&] { CameraFromJson(j, "camera.json"); }), HasSubstr("format"));
}

TEST(FrameFormat, DepthPngKeepsTheFifthOfAMillimetre) {
  const Frame f = SmallFrame();
  const auto bytes = EncodeDepthPng(f.depth, "depth.png");
  const cv::Mat back = DecodeDepthPng(bytes, "depth.png", 8, 6);
  ASSERT_EQ(back.type(), CV_32FC1);
  EXPECT_EQ(back.at<float>(1, 2), 0.0f);
  EXPECT_NEAR(back.at<float>(2, 3), 0.91234, 1e-4);
  EXPECT_NEAR(back.at<float>(0, 0), 0.9, 1e-6);
  // The raw PNG holds TUM units.
  const cv::Mat raw = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  EXPECT_EQ(raw.at<std::uint16_t>(0, 0), 4500);
}

// A PNG's header is read before OpenCV decodes it: 30 bytes announcing 100000 x 100000 pixels
// would otherwise ask for 20 GB, and bytes in another format (here a BMP) would reach OpenCV's
// other decoders.
TEST(FrameFormat, PngHeaderIsCheckedBeforeDecoding) {
  const std::vector<unsigned char> huge{0x89, 'P', 'N',  'G',  '\r', '\n', 0x1a, '\n', 0,    0,
                                        0,    13,  'I',  'H',  'D',  'R',  0,    1,    0x86, 0xa0,
                                        0,    1,   0x86, 0xa0, 16,   0,    0,    0,    0,    0};
  EXPECT_THAT(ErrorOf([&] { DecodeDepthPng(huge, "f/depth.png"); }),
              HasSubstr("f/depth.png: depth PNG of 100000 x 100000 pixels: larger than any"));
  EXPECT_THAT(ErrorOf([&] { DecodeDepthPng(huge, "f/depth.png", 8, 6); }),
              HasSubstr("f/depth.png: depth image is 100000 x 100000, camera.json says 8 x 6"));
  std::vector<unsigned char> bmp;
  cv::imencode(".bmp", cv::Mat(6, 8, CV_8UC3, cv::Scalar(1, 2, 3)), bmp);
  EXPECT_THAT(ErrorOf([&] { DecodeColorPng(bmp, "f/color.png", 8, 6); }),
              HasSubstr("f/color.png: not a readable image (expected a colour PNG)"));
}

TEST(FrameFormat, DepthPngOfTheWrongTypeOrSizeIsRejected) {
  std::vector<unsigned char> eight_bit;
  cv::imencode(".png", cv::Mat(6, 8, CV_8UC1, cv::Scalar(3)), eight_bit);
  EXPECT_THAT(ErrorOf([&] { DecodeDepthPng(eight_bit, "f/depth.png", 8, 6); }),
              HasSubstr("f/depth.png: depth PNG must be 16-bit with 1 channel"));
  const auto bytes = EncodeDepthPng(SmallFrame().depth, "depth.png");
  EXPECT_THAT(ErrorOf([&] { DecodeDepthPng(bytes, "f/depth.png", 640, 480); }),
              HasSubstr("depth image is 8 x 6, camera.json says 640 x 480"));
  EXPECT_THAT(ErrorOf([&] { DecodeDepthPng({}, "f/depth.png"); }), HasSubstr("empty file"));
  const std::vector<unsigned char> junk{1, 2, 3, 4};
  EXPECT_THAT(ErrorOf([&] { DecodeDepthPng(junk, "f/depth.png"); }),
              HasSubstr("not a readable image"));
  std::vector<unsigned char> grey;
  cv::imencode(".png", cv::Mat(6, 8, CV_8UC1, cv::Scalar(3)), grey);
  EXPECT_THAT(ErrorOf([&] { DecodeColorPng(grey, "f/color.png", 8, 6); }),
              HasSubstr("8-bit with 3 channels"));
}

void WriteArtifact(const fs::path& dir, const Frame& f) {
  ArtifactWriter w(dir, kFrameKind, false);
  WriteFrameFiles(w.PathFor(kFrameCameraFile).parent_path(), f);
  w.Commit();
}

TEST(FrameFormat, FrameDirectoryRoundTrips) {
  testing::TestDir dir;
  WriteArtifact(dir.path() / "frame", SmallFrame());
  const Frame back = ReadFrame(dir.path() / "frame");
  EXPECT_EQ(back.camera.width, 8);
  EXPECT_NEAR(back.depth.at<float>(2, 3), 0.91234, 1e-4);
  EXPECT_EQ(back.color.at<cv::Vec3b>(0, 0), cv::Vec3b(10, 20, 30));
  ASSERT_EQ(back.cloud.rows(), 48);
  EXPECT_TRUE(std::isnan(back.cloud(1 * 8 + 2, 0)));
  EXPECT_NEAR(back.cloud(0, 2), 0.5, 1e-6);
}

TEST(FrameFormat, SeveralDepthFramesRoundTripAndAreNumberedWithoutGaps) {
  testing::TestDir dir;
  Frame three = SmallFrame();
  three.more_depths = {cv::Mat(6, 8, CV_32FC1, cv::Scalar(0.901f)),
                       cv::Mat(6, 8, CV_32FC1, cv::Scalar(0.902f))};
  const fs::path f = dir.path() / "frame";
  WriteArtifact(f, three);
  EXPECT_TRUE(fs::exists(f / "depth_2.png"));
  const Frame back = ReadFrame(f);
  ASSERT_EQ(back.frames(), 3);
  EXPECT_NEAR(back.more_depths[1].at<float>(0, 0), 0.902, 1e-4);
  // A frame of one depth image reads as before.
  WriteArtifact(dir.path() / "one", SmallFrame());
  EXPECT_EQ(ReadFrame(dir.path() / "one").frames(), 1);

  ReadFrameOptions no_manifest;
  no_manifest.verify_manifest = false;
  fs::rename(f / "depth_2.png", f / "depth_4.png");
  EXPECT_THAT(ErrorOf([&] { ReadFrame(f, no_manifest); }),
              HasSubstr("depth_2.png: missing: depth frames are numbered without gaps"));
  fs::rename(f / "depth_4.png", f / "depth_x.png");
  EXPECT_THAT(ErrorOf([&] { ReadFrame(f, no_manifest); }), HasSubstr("depth_<k>.png"));
  fs::remove(f / "depth_x.png");
  cv::imwrite((f / "depth_2.png").string(), cv::Mat(3, 8, CV_16UC1, cv::Scalar(1)));
  EXPECT_THAT(ErrorOf([&] { ReadFrame(f, no_manifest); }), HasSubstr("depth_2.png"));
  Frame bad = SmallFrame();
  bad.more_depths = {cv::Mat(6, 8, CV_8UC1, cv::Scalar(1))};
  EXPECT_THAT(ErrorOf([&] { ValidateFrame(bad, "mem"); }), HasSubstr("depth_2.png"));
}

TEST(FrameFormat, BrokenFrameDirectoriesFailWithTheFileNamed) {
  testing::TestDir dir;
  const fs::path f = dir.path() / "frame";
  WriteArtifact(f, SmallFrame());
  ReadFrameOptions no_manifest;
  no_manifest.verify_manifest = false;

  // A depth image of another size than camera.json says.
  Frame other = SmallFrame();
  other.camera.width = 4;
  other.camera.cx = 1.5;
  std::ofstream(f / kFrameCameraFile) << CameraToJson(other.camera).dump();
  EXPECT_THAT(ErrorOf([&] { ReadFrame(f, no_manifest); }),
              HasSubstr("depth.png: depth image is 8 x 6, camera.json says 4 x 6"));
  // The manifest notices the edit, too.
  EXPECT_THAT(ErrorOf([&] { ReadFrame(f); }), HasSubstr("frame"));

  fs::remove(f / kFrameCameraFile);
  EXPECT_THAT(ErrorOf([&] { ReadFrame(f, no_manifest); }), HasSubstr("camera.json: missing"));

  std::ofstream(f / kFrameCameraFile) << CameraToJson(SmallCamera()).dump();
  cv::imwrite((f / kFrameDepthFile).string(), cv::Mat(6, 8, CV_8UC1, cv::Scalar(1)));
  EXPECT_THAT(ErrorOf([&] { ReadFrame(f, no_manifest); }), HasSubstr("16-bit"));

  const auto depth = EncodeDepthPng(SmallFrame().depth, "depth.png");
  std::ofstream(f / kFrameDepthFile, std::ios::binary)
      .write(reinterpret_cast<const char*>(depth.data()),
             static_cast<std::streamsize>(depth.size()));
  WriteOrganisedPcd((f / kFrameCloudFile).string(), Points3::Zero(12, 3), 4, 3);
  EXPECT_THAT(ErrorOf([&] { ReadFrame(f, no_manifest); }),
              HasSubstr("organised cloud must be 8 x 6"));
  std::ofstream(f / kFrameCloudFile, std::ios::trunc).close();
  EXPECT_THAT(ErrorOf([&] { ReadFrame(f, no_manifest); }), HasSubstr("empty file"));
  ReadFrameOptions no_cloud = no_manifest;
  no_cloud.read_cloud = false;
  EXPECT_NO_THROW(ReadFrame(f, no_cloud));

  EXPECT_THAT(ErrorOf([&] { ReadFrame(dir.path() / "nothing"); }),
              HasSubstr("not a frame directory"));
}

TEST(FrameFormat, WriterRefusesInconsistentFrames) {
  testing::TestDir dir;
  Frame f = SmallFrame();
  f.color = cv::Mat(6, 7, CV_8UC3);
  EXPECT_THAT(ErrorOf([&] { WriteFrameFiles(dir.path(), f); }), HasSubstr("colour image size"));
  f = SmallFrame();
  f.cloud = Points3::Zero(5, 3);
  EXPECT_THAT(ErrorOf([&] { WriteFrameFiles(dir.path(), f); }), HasSubstr("width * height"));
}

}  // namespace
}  // namespace bodyspace::io
