#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace bodyspace::io {

// An RGB colour (0..255 per channel).
struct Color {
  std::uint8_t r = 0, g = 0, b = 0;
};
// The i-th colour of a qualitative palette (Okabe-Ito, readable by colour-blind viewers);
// cycles.
Color PaletteColor(int i);
// A colour on a sequential scale (viridis-like) for t in [0, 1], e.g. reward fields.
Color ScaleColor(double t);

struct FigureOptions {
  int width = 900;   // px
  int height = 560;  // px
  std::string title;
  std::string x_label;
  std::string y_label;
  bool log_y = false;  // logarithmic y axis (non-positive values are dropped)
};

// A small 2-D plotting canvas on OpenCV: axes with ticks and labels, line series, scatter points,
// segments, rectangles (histogram bars, Gantt charts), text, and a legend of labelled items.
// Data ranges come from the items unless set; everything is drawn at Render()/SavePng() time,
// so items can be added in any order.
class Figure {
 public:
  explicit Figure(FigureOptions options = {});

  FigureOptions& options() { return options_; }
  // Fixes an axis range (data units); by default it spans the items with a small margin.
  void SetXRange(double lo, double hi);
  void SetYRange(double lo, double hi);

  void AddLine(const std::vector<double>& x, const std::vector<double>& y, Color color,
               const std::string& label = "", int thickness = 2);
  void AddScatter(const std::vector<double>& x, const std::vector<double>& y, Color color,
                  const std::string& label = "", int radius = 3);
  // One colour per point (e.g. a field's value); `label` uses the first colour in the legend.
  void AddScatter(const std::vector<double>& x, const std::vector<double>& y,
                  const std::vector<Color>& colors, const std::string& label = "", int radius = 3);
  void AddSegment(double x0, double y0, double x1, double y1, Color color, int thickness = 1);
  // Axis-aligned rectangle in data units, filled (and outlined in a darker shade).
  void AddRect(double x0, double y0, double x1, double y1, Color color,
               const std::string& label = "");
  // Histogram of `values` in `bins` equal bins over [lo, hi] (the data's range when lo >= hi),
  // drawn as bars; values outside are counted in the edge bins.
  void AddHistogram(const std::vector<double>& values, int bins, Color color,
                    const std::string& label = "", double lo = 0, double hi = 0);
  // A vertical or horizontal reference line across the plot.
  void AddVerticalLine(double x, Color color, const std::string& label = "");
  void AddHorizontalLine(double y, Color color, const std::string& label = "");
  void AddText(double x, double y, const std::string& text, Color color = {0, 0, 0});

  cv::Mat Render() const;  // BGR, 8 bit
  // Writes the figure as PNG atomically; throws Error naming the path on failure.
  void SavePng(const std::string& path) const;

 private:
  enum class Kind { kLine, kScatter, kSegment, kRect, kVLine, kHLine, kText };
  struct Item {
    Kind kind;
    std::vector<double> x, y;
    std::vector<Color> colors;
    Color color;
    std::string label;
    int size = 1;
  };
  FigureOptions options_;
  std::vector<Item> items_;
  bool fixed_x_ = false, fixed_y_ = false;
  double x_lo_ = 0, x_hi_ = 1, y_lo_ = 0, y_hi_ = 1;
};

// Tick positions at 1-2-5 steps covering [lo, hi] (about `target` of them).
std::vector<double> NiceTicks(double lo, double hi, int target = 6);

}  // namespace bodyspace::io
