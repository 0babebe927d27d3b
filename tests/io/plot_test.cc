#include "io/plot.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "io/error.h"

namespace bodyspace::io {
namespace {

TEST(NiceTicks, UsesOneTwoFiveSteps) {
  EXPECT_EQ(NiceTicks(0, 10, 5), (std::vector<double>{0, 2, 4, 6, 8, 10}));
  EXPECT_EQ(NiceTicks(-0.3, 0.3, 3), (std::vector<double>{-0.2, 0, 0.2}));
  EXPECT_TRUE(NiceTicks(1, 1).empty());
}

int InkPixels(const cv::Mat& image, cv::Vec3b color) {
  int n = 0;
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) n += image.at<cv::Vec3b>(y, x) == color;
  }
  return n;
}

TEST(Figure, DrawsItemsInTheirColours) {
  FigureOptions o;
  o.width = 400;
  o.height = 300;
  o.title = "test";
  o.x_label = "x";
  o.y_label = "y";
  Figure f(o);
  const Color red{220, 0, 0}, blue{0, 0, 220}, green{0, 160, 0};
  f.AddLine({0, 1, 2, 3}, {0, 1, 4, 9}, red, "square", 3);
  f.AddScatter({0.5, 2.5}, {5, 5}, blue, "points", 5);
  f.AddRect(1, 0, 2, 2, green, "bar");
  const cv::Mat image = f.Render();
  EXPECT_EQ(image.cols, 400);
  EXPECT_EQ(image.rows, 300);
  EXPECT_GT(InkPixels(image, {0, 0, 220}), 40);   // BGR of red
  EXPECT_GT(InkPixels(image, {220, 0, 0}), 40);   // blue
  EXPECT_GT(InkPixels(image, {0, 160, 0}), 200);  // green bar
}

TEST(Figure, HistogramOnALogAxisAndSavePng) {
  FigureOptions o;
  o.log_y = true;
  Figure f(o);
  std::vector<double> values;
  for (int i = 0; i < 1000; ++i) values.push_back(i % 10 == 0 ? 5.0 : 0.5);
  f.AddHistogram(values, 10, PaletteColor(0), "errors");
  f.AddVerticalLine(1.0, PaletteColor(1), "rmse");
  const std::string path =
      (std::filesystem::temp_directory_path() / ("plot_test_" + std::to_string(getpid()) + ".png"))
          .string();
  f.SavePng(path);
  const cv::Mat read = cv::imread(path);
  ASSERT_FALSE(read.empty());
  EXPECT_EQ(read.cols, o.width);
  EXPECT_EQ(read.rows, o.height);
  // A file where a directory should be: the write fails with an Error naming the path.
  EXPECT_THROW(f.SavePng(path + "/x.png"), Error);
  std::filesystem::remove(path);
}

TEST(Colors, PaletteCyclesAndScaleIsMonotoneInBrightness) {
  EXPECT_EQ(PaletteColor(0).r, PaletteColor(8).r);
  const Color lo = ScaleColor(0), hi = ScaleColor(1);
  EXPECT_LT(lo.r + lo.g + lo.b, hi.r + hi.g + hi.b);
}

}  // namespace
}  // namespace bodyspace::io
