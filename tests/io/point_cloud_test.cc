#include "io/point_cloud.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "io/atomic_file.h"
#include "io/error.h"
#include "tests/io/test_dir.h"

namespace bodyspace::io {
namespace {
using ::testing::HasSubstr;

std::string ErrorOf(const std::string& path) {
  try {
    ReadPcd(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Pcd, RoundTripKeepsOrderAndFloatPrecision) {
  testing::TestDir dir;
  Points3 p(4, 3);
  p << 0.1, 0.2, 0.3, -0.1, 0.4, 0.05, 0.0, 0.0, 0.0, 0.5, -0.3, 0.35;
  WritePcd(dir / "c.pcd", p);
  const Points3 back = ReadPcd(dir / "c.pcd");
  ASSERT_EQ(back.rows(), 4);
  EXPECT_LT((back - p).cwiseAbs().maxCoeff(), 1e-7);
}

TEST(Pcd, BrokenInputs) {
  testing::TestDir dir;
  EXPECT_THAT(ErrorOf(dir / "missing.pcd"), HasSubstr("no such file"));
  WriteFileAtomic(dir / "empty.pcd", std::string());
  EXPECT_THAT(ErrorOf(dir / "empty.pcd"), HasSubstr("empty file"));
  WriteFileAtomic(dir / "junk.pcd", std::string("this is not a point cloud\n"));
  EXPECT_THAT(ErrorOf(dir / "junk.pcd"), HasSubstr("junk.pcd"));
  WriteFileAtomic(dir / "nan.pcd", std::string("VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
                                               "COUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
                                               "POINTS 2\nDATA ascii\n0.1 0.2 0.3\nnan 0.1 0.1\n"));
  EXPECT_THAT(ErrorOf(dir / "nan.pcd"), HasSubstr("point 1 is NaN"));
  EXPECT_EQ(ReadPcd(dir / "nan.pcd", /*drop_non_finite=*/true).rows(), 1);
  WriteFileAtomic(dir / "zero.pcd", std::string("VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
                                                "COUNT 1 1 1\nWIDTH 0\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
                                                "POINTS 0\nDATA ascii\n"));
  EXPECT_THAT(ErrorOf(dir / "zero.pcd"), HasSubstr("zero.pcd"));
  Points3 p(2, 3);
  p << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6;
  WritePcd(dir / "t.pcd", p);
  std::string bytes = ReadFile(dir / "t.pcd");
  WriteFileAtomic(dir / "t.pcd", bytes.substr(0, bytes.size() - 10));
  EXPECT_THAT(ErrorOf(dir / "t.pcd"), HasSubstr("t.pcd"));
}

}  // namespace
}  // namespace bodyspace::io
