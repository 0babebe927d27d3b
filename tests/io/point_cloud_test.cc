#include "io/point_cloud.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <utility>
#include <vector>

#include "io/atomic_file.h"
#include "io/error.h"
#include "io/frame_format.h"
#include "io/pcd_baseline.h"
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

// The checks before PCL reads (layout, sizes) accept what PCL writes in each of its encodings.
TEST(Pcd, ReadsAsciiBinaryAndCompressed) {
  testing::TestDir dir;
  std::vector<float> xyz;
  for (int i = 0; i < 5; ++i) xyz.insert(xyz.end(), {0.1f * i, -0.2f, 0.3f});
  using baseline::PcdEncoding;
  for (const auto& [name, encoding] :
       {std::pair{"a.pcd", PcdEncoding::kAscii}, std::pair{"b.pcd", PcdEncoding::kBinary},
        std::pair{"c.pcd", PcdEncoding::kBinaryCompressed}}) {
    ASSERT_EQ(baseline::WritePcdXyz(dir / name, xyz, 5, 1, true, encoding),
              baseline::PcdStatus::kOk);
  }
  for (const char* name : {"a.pcd", "b.pcd", "c.pcd"}) {
    const Points3 p = ReadPcd(dir / name);
    ASSERT_EQ(p.rows(), 5) << name;
    EXPECT_NEAR(p(4, 0), 0.4, 1e-6) << name;
  }
}

TEST(Pcd, BrokenInputs) {
  testing::TestDir dir;
  EXPECT_THAT(ErrorOf(dir / "missing.pcd"), HasSubstr("no such file"));
  WriteFileAtomic(dir / "empty.pcd", std::string());
  EXPECT_THAT(ErrorOf(dir / "empty.pcd"), HasSubstr("empty file"));
  WriteFileAtomic(dir / "junk.pcd", std::string("this is not a point cloud\n"));
  EXPECT_THAT(ErrorOf(dir / "junk.pcd"), HasSubstr("junk.pcd"));
  WriteFileAtomic(dir / "nan.pcd",
                  std::string("VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
                              "COUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
                              "POINTS 2\nDATA ascii\n0.1 0.2 0.3\nnan 0.1 0.1\n"));
  EXPECT_THAT(ErrorOf(dir / "nan.pcd"), HasSubstr("point 1 is NaN"));
  EXPECT_EQ(ReadPcd(dir / "nan.pcd", /*drop_non_finite=*/true).rows(), 1);
  WriteFileAtomic(dir / "zero.pcd",
                  std::string("VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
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

// Inputs found by tests/fuzz/pcd_fuzz and frame_fuzz (issue 24), as they crashed.
std::string OrganisedErrorOf(const std::string& path) {
  try {
    ReadOrganisedPcd(path, 4, 3);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// PCL's readHeader threw std::out_of_range (not an Error) on NUL bytes in the FIELDS line.
TEST(Pcd, FuzzFoundFieldsLineWithNulBytes) {
  testing::TestDir dir;
  static constexpr char kPcd[] =
      "# .PCD v0.7 - Point Cloud Data file format\n"
      "VERSION 0.7\n"
      "FIELDS x \000\000\000\000\000\000\000IN\263\3370 0 0 1 0 0 0\n"
      "POINTS 12\n"
      "DATA.binary\n"
      "\000\000\300\177\000\000\300\177\000\000\300\177\000\000\000\077\000\000\000\077\000\000"
      "\000\077\000\000\000\077\000\000\000\077\000\000\000\077\000\000\000\077\000\000\000\077";
  const std::string pcd(kPcd, sizeof(kPcd) - 1);
  WriteFileAtomic(dir / "nul.pcd", pcd);
  EXPECT_THAT(ErrorOf(dir / "nul.pcd"), HasSubstr("nul.pcd: not a readable PCD file (bad header"));
  EXPECT_THAT(OrganisedErrorOf(dir / "nul.pcd"), HasSubstr("nul.pcd: not a readable PCD file"));
}

// A header that ends before WIDTH and POINTS: PCL's conversion indexed the empty cloud (UBSan:
// reference binding to null pointer in pcl::fromPCLPointCloud2).
TEST(Pcd, FuzzFoundHeaderWithoutPoints) {
  testing::TestDir dir;
  WriteFileAtomic(dir / "short.pcd",
                  std::string("# .PCD v0.7 - Point Cloud Data file format\n"
                              "VERSION 0.7\n"
                              "FIELDS x y z\n"
                              "SIZE 4 4 4\n"
                              "TYPE F F F\n"
                              "COU\314\314=\315\314'\276R\270\236>\315\314L>\315\314L\276\n"
                              "\327\243>\232\231\231>\315\314L\276\303\365\250>\315\314\314>"
                              "\315\314L\276{\024\256>"));
  const std::string e = ErrorOf(dir / "short.pcd");
  EXPECT_THAT(e, HasSubstr("short.pcd: "));
  EXPECT_THAT(OrganisedErrorOf(dir / "short.pcd"), HasSubstr("short.pcd: "));
}

// The header's point count is checked against what the file can hold before PCL allocates it.
TEST(Pcd, HeaderPromisingMorePointsThanTheFileHolds) {
  testing::TestDir dir;
  WriteFileAtomic(dir / "big.pcd", std::string("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
                                               "COUNT 1 1 1\nWIDTH 100000000\nHEIGHT 100\n"
                                               "POINTS 10000000000\nDATA binary\n0123456789ab"));
  EXPECT_THAT(
      ErrorOf(dir / "big.pcd"),
      HasSubstr(
          "big.pcd: header promises 10000000000 points of 12 bytes, more than the file can hold"));
}

// Found by tests/fuzz/pcd_fuzz: SIZE and TYPE disagreeing with the fields made PCL's conversion
// read past the data (ASan: heap-buffer-overflow in pcl::fromPCLPointCloud2).
TEST(Pcd, FuzzFoundLayoutDisagreeingWithTheFields) {
  testing::TestDir dir;
  static constexpr char kPcd[] =
      "# .PCD v0.7 - Point Cloud D7 - Point Cloud Data file format\n"
      "VERSION 0.7\n"
      "FIELDS x y z\n"
      "SIZE 2 4OUNTIGHT 1\n"
      "VIEWPOINT 0 0 0 1 0 0 0\n"
      "POINTS 5\n"
      "DATA binary\n"
      "\000\000\000\000\315\314L\276\232\231\231>\315\314\314=\315\314L\276R\270\236>\315"
      "\314L>\315\314L\276\n"
      "\327\243>\232\231\231>\315\314L\276\303\365\250>\315\314\314>\315\314L\276{\024\256"
      ">\324";
  WriteFileAtomic(dir / "layout.pcd", std::string(kPcd, sizeof(kPcd) - 1));
  EXPECT_THAT(ErrorOf(dir / "layout.pcd"), HasSubstr("layout.pcd: PCD field"));
}

// Found by tests/fuzz/pcd_fuzz: compressed data announcing a 4 GB uncompressed size, which PCL
// allocated before comparing it with the header's 5 points (libFuzzer: out-of-memory).
TEST(Pcd, FuzzFoundCompressedSizeBeyondThePoints) {
  testing::TestDir dir;
  static constexpr char kPcd[] =
      "# .PC - Point Cloud Data file format\n"
      "VERSION 0.7\n"
      "FIELDS x y z\n"
      "SIZE 4 4 4\n"
      "TYPE F F F\n"
      "COUNT 1 1 1\n"
      "WIDTH 5\n"
      "HEIGHT 1\n"
      "VIEWPOINT 0 0 0 1 0 0 0\n"
      "POINTS 5\n"
      "DATA binary_compressed\n"
      "%\000\000\000<\000\365\365\365\365\365\365\365\365\365\365\365\365\365\365\365\365"
      "\365\365\365\365\365\365\365\365\365\365\365\365\365\365\000\000\017\000\000\000\000"
      "\315\314\314=\315IZE \231\231> \013 \003\001L\276 \017\340\004\003@\033\340\005\003"
      "\001\231>";
  WriteFileAtomic(dir / "lzf.pcd", std::string(kPcd, sizeof(kPcd) - 1));
  EXPECT_THAT(
      ErrorOf(dir / "lzf.pcd"),
      HasSubstr("lzf.pcd: compressed PCD data: sizes 37 and 4126474300 bytes do not match"));
}

// Found by tests/fuzz/frame_fuzz: a COUNT beyond int's range, which PCL's readHeader turned into a
// 51 GB allocation (ASan: allocator is out of memory).
TEST(Pcd, FuzzFoundCountBeyondIntRange) {
  testing::TestDir dir;
  static constexpr char kPcd[] =
      "# .Pfile fobmat\n"
      "VERSION 0.7\n"
      "FIELDS x y z\n"
      "SIZE 3 4 ://4\n"
      "TYPE F\377\377\377\377 V F\n"
      "COUNT 1 99999999999999999999999999999999999999999999999999999999999999991 1\n"
      "WIDTH 4\n"
      "HEIGHT 3\n"
      "VIEWPOINT 0 0 0 1 0 0 0\n"
      "POINTS 12\n"
      "DArmat\n"
      "VRES\000\000\000\000\000\000depth_\077\000\077\000\000\000\077\000\000\000\077";
  WriteFileAtomic(dir / "count.pcd", std::string(kPcd, sizeof(kPcd) - 1));
  EXPECT_THAT(OrganisedErrorOf(dir / "count.pcd"), HasSubstr("count.pcd: header promises"));
}

// Found by tests/fuzz/pcd_fuzz: FIELDS given three times and POINTS without WIDTH made PCL's
// conversion read past its data (ASan: heap-buffer-overflow in pcl::fromPCLPointCloud2).
TEST(Pcd, FuzzFoundPointsDisagreeingWithWidth) {
  testing::TestDir dir;
  static constexpr char kPcd[] =
      "# .PCD v0.7 - Point Cloud DaAa file format\n"
      "VERSION 0.7\n"
      "FIELDS x y z 0\n"
      "POINTS 5\n"
      "FIELDS x y z 0\3140.7\000\0007\n"
      "FIELDS x y z 0\000\000\077\000*\000\000\077\377\377_@\377\377\377\377\377\377\377"
      "\377\377\377\377\377\377\377\377\377\377\377\377\377\377\377I\0007 \314=\235\000\000"
      "\000\000\000\000\000\315\314L\276R\270\236>\315\365\250>\315\314\314>\315\314L\276"
      "{\024\256>";
  WriteFileAtomic(dir / "points.pcd", std::string(kPcd, sizeof(kPcd) - 1));
  EXPECT_THAT(ErrorOf(dir / "points.pcd"), HasSubstr("points.pcd: "));
}

// Found by tests/fuzz/pcd_fuzz: PCL takes keywords by their prefix and splits on '\r', so
// "POINTS4444...\r4444..." announced 10^17 points to its readHeader (out-of-memory).
TEST(Pcd, FuzzFoundKeywordByPrefix) {
  testing::TestDir dir;
  WriteFileAtomic(dir / "prefix.pcd",
                  std::string("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
                              "POINTS4444444444444444\r444444444444444444DATA44444444\r4444\n"
                              "DATA binary\n0123456789ab"));
  EXPECT_THAT(ErrorOf(dir / "prefix.pcd"), HasSubstr("prefix.pcd: header promises"));
}

// Found by tests/fuzz/pcd_fuzz (a timeout): a second POINTS line, after a first of 14 million
// points, hid the first from the header check, and PCL's readHeader sized its buffer for each
// (over 30 s under ASan for a 250-byte file).
TEST(Pcd, FuzzFoundPointsGivenTwice) {
  testing::TestDir dir;
  static constexpr char kPcd[] =
      "# .PLDS x y\n"
      "FIELDS \000\077\000\000\000\077\000\000\000\077\000\000\077\000l\000\000\077\000\000\000"
      "\077\017\001\000\000t C\077\000\000\000\077\000\000\000IELDS \357 y# .PCD v\327.7 - Pkin"
      "t Cloud Data fia file\363\377\377\377\377\377\377\377\377\377\377\377\377x t Clx y# .PCD"
      "IEL\000\000\000\000\000\000\000\000\000\000\000\000DS x y \000\000`@\000\022# . z\n"
      "VIEWPOINT 0 0 0 1 0 0 0\n"
      "POINTS 14444444=2\n"
      "0 0 0\n"
      "POINTS 12\000\000D\000\000\000\077\200\000\000\077\000\000\000\077\000\000\000\077\000"
      "\000\000\000\000IJT";
  WriteFileAtomic(dir / "twice.pcd", std::string(kPcd, sizeof(kPcd) - 1));
  EXPECT_THAT(ErrorOf(dir / "twice.pcd"), HasSubstr("twice.pcd: header promises 14444444 points"));
  EXPECT_THAT(OrganisedErrorOf(dir / "twice.pcd"), HasSubstr("twice.pcd: header promises"));
}

}  // namespace
}  // namespace bodyspace::io
