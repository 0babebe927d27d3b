#include "io/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "io/atomic_file.h"
#include "io/error.h"

namespace bodyspace::io {

namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kTickFont = 0.45;
constexpr double kLabelFont = 0.55;
constexpr double kTitleFont = 0.7;

cv::Scalar Bgr(Color c) { return cv::Scalar(c.b, c.g, c.r); }

Color Darker(Color c) {
  return {static_cast<std::uint8_t>(c.r * 0.6), static_cast<std::uint8_t>(c.g * 0.6),
          static_cast<std::uint8_t>(c.b * 0.6)};
}

std::string TickText(double v, double step) {
  char buffer[32];
  if (v == 0) return "0";
  const double a = std::abs(v);
  if (a >= 1e5 || a < 1e-3) {
    std::snprintf(buffer, sizeof(buffer), "%.3g", v);
  } else {
    const int decimals = std::max(0, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
    std::snprintf(buffer, sizeof(buffer), "%.*f", std::min(decimals, 6), v);
  }
  return buffer;
}

}  // namespace

Color PaletteColor(int i) {
  static const Color kPalette[] = {{0, 114, 178},  {230, 159, 0},   {0, 158, 115},  {213, 94, 0},
                                   {86, 180, 233}, {204, 121, 167}, {240, 228, 66}, {0, 0, 0}};
  const int n = sizeof(kPalette) / sizeof(kPalette[0]);
  return kPalette[((i % n) + n) % n];
}

Color ScaleColor(double t) {
  // Piecewise-linear through five viridis anchors.
  static const double kAnchors[5][3] = {
      {68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
  t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0) * 4;
  const int i = std::min(3, static_cast<int>(t));
  const double f = t - i;
  auto mix = [&](int c) {
    return static_cast<std::uint8_t>(
        std::lround(kAnchors[i][c] * (1 - f) + kAnchors[i + 1][c] * f));
  };
  return {mix(0), mix(1), mix(2)};
}

std::vector<double> NiceTicks(double lo, double hi, int target) {
  std::vector<double> ticks;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return ticks;
  const double raw = (hi - lo) / std::max(1, target);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double step = magnitude;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * magnitude;
    if (step >= raw) break;
  }
  for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + step * 1e-9; v += step) {
    ticks.push_back(std::abs(v) < step * 1e-9 ? 0.0 : v);
  }
  return ticks;
}

Figure::Figure(FigureOptions options) : options_(std::move(options)) {}

void Figure::SetXRange(double lo, double hi) {
  fixed_x_ = true;
  x_lo_ = lo;
  x_hi_ = hi;
}

void Figure::SetYRange(double lo, double hi) {
  fixed_y_ = true;
  y_lo_ = lo;
  y_hi_ = hi;
}

void Figure::AddLine(const std::vector<double>& x, const std::vector<double>& y, Color color,
                     const std::string& label, int thickness) {
  items_.push_back({Kind::kLine, x, y, {}, color, label, thickness});
}

void Figure::AddScatter(const std::vector<double>& x, const std::vector<double>& y, Color color,
                        const std::string& label, int radius) {
  items_.push_back({Kind::kScatter, x, y, {}, color, label, radius});
}

void Figure::AddScatter(const std::vector<double>& x, const std::vector<double>& y,
                        const std::vector<Color>& colors, const std::string& label, int radius) {
  items_.push_back(
      {Kind::kScatter, x, y, colors, colors.empty() ? Color{} : colors[0], label, radius});
}

void Figure::AddSegment(double x0, double y0, double x1, double y1, Color color, int thickness) {
  items_.push_back({Kind::kSegment, {x0, x1}, {y0, y1}, {}, color, "", thickness});
}

void Figure::AddRect(double x0, double y0, double x1, double y1, Color color,
                     const std::string& label) {
  items_.push_back({Kind::kRect, {x0, x1}, {y0, y1}, {}, color, label, 1});
}

void Figure::AddHistogram(const std::vector<double>& values, int bins, Color color,
                          const std::string& label, double lo, double hi) {
  if (values.empty() || bins < 1) return;
  if (!(hi > lo)) {
    lo = *std::min_element(values.begin(), values.end());
    hi = *std::max_element(values.begin(), values.end());
    if (!(hi > lo)) hi = lo + 1;
  }
  std::vector<double> counts(bins, 0.0);
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    const int b = std::clamp(static_cast<int>((v - lo) / (hi - lo) * bins), 0, bins - 1);
    counts[b] += 1;
  }
  const double width = (hi - lo) / bins;
  for (int b = 0; b < bins; ++b) {
    AddRect(lo + b * width, 0, lo + (b + 1) * width, counts[b], color, b == 0 ? label : "");
  }
}

void Figure::AddVerticalLine(double x, Color color, const std::string& label) {
  items_.push_back({Kind::kVLine, {x}, {}, {}, color, label, 1});
}

void Figure::AddHorizontalLine(double y, Color color, const std::string& label) {
  items_.push_back({Kind::kHLine, {}, {y}, {}, color, label, 1});
}

void Figure::AddText(double x, double y, const std::string& text, Color color) {
  items_.push_back({Kind::kText, {x}, {y}, {}, color, text, 1});
}

cv::Mat Figure::Render() const {
  const bool log_y = options_.log_y;
  auto ty = [&](double y) { return log_y ? (y > 0 ? std::log10(y) : NAN) : y; };

  // Data ranges (in transformed y).
  double xl = std::numeric_limits<double>::infinity(), xh = -xl, yl = xl, yh = -xl;
  for (const Item& it : items_) {
    for (double v : it.x) {
      if (std::isfinite(v)) xl = std::min(xl, v), xh = std::max(xh, v);
    }
    for (double v : it.y) {
      // Bars start at 0, which a log axis cannot show: let their tops set the range.
      if (log_y && it.kind == Kind::kRect && v == 0) continue;
      const double t = ty(v);
      if (std::isfinite(t)) yl = std::min(yl, t), yh = std::max(yh, t);
    }
  }
  if (fixed_x_) xl = x_lo_, xh = x_hi_;
  if (fixed_y_) yl = ty(y_lo_), yh = ty(y_hi_);
  if (!std::isfinite(xl)) xl = 0, xh = 1;
  if (!std::isfinite(yl)) yl = 0, yh = 1;
  if (!(xh > xl)) xl -= 0.5, xh += 0.5;
  if (!(yh > yl)) yl -= 0.5, yh += 0.5;
  if (!fixed_x_) {
    const double m = 0.03 * (xh - xl);
    xl -= m, xh += m;
  }
  if (!fixed_y_) {
    const double m = 0.05 * (yh - yl);
    yl -= m, yh += m;
  }

  const int w = options_.width, h = options_.height;
  cv::Mat image(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  const int left = 80, right = 20, top = options_.title.empty() ? 20 : 45, bottom = 60;
  const cv::Rect plot(left, top, std::max(10, w - left - right), std::max(10, h - top - bottom));
  auto px = [&](double x) { return plot.x + (x - xl) / (xh - xl) * plot.width; };
  auto py = [&](double y_t) { return plot.y + plot.height - (y_t - yl) / (yh - yl) * plot.height; };
  auto point = [&](double x, double y) {
    return cv::Point(static_cast<int>(std::lround(px(x))),
                     static_cast<int>(std::lround(py(ty(y)))));
  };

  // Grid and ticks.
  const cv::Scalar grid(230, 230, 230), ink(40, 40, 40);
  std::vector<double> xticks = NiceTicks(xl, xh, std::max(2, plot.width / 110));
  const double xstep = xticks.size() > 1 ? xticks[1] - xticks[0] : 1;
  for (double t : xticks) {
    const int x = static_cast<int>(std::lround(px(t)));
    cv::line(image, {x, plot.y}, {x, plot.y + plot.height}, grid, 1);
    const std::string s = TickText(t, xstep);
    int base = 0;
    const cv::Size size = cv::getTextSize(s, kFont, kTickFont, 1, &base);
    cv::putText(image, s, {x - size.width / 2, plot.y + plot.height + 18}, kFont, kTickFont, ink, 1,
                cv::LINE_AA);
  }
  std::vector<double> yticks;
  if (log_y) {
    for (double e = std::floor(yl); e <= std::ceil(yh); e += 1) {
      if (e >= yl && e <= yh) yticks.push_back(e);
    }
    if (yticks.size() < 2) yticks = NiceTicks(yl, yh, 5);
  } else {
    yticks = NiceTicks(yl, yh, std::max(2, plot.height / 70));
  }
  const double ystep = yticks.size() > 1 ? yticks[1] - yticks[0] : 1;
  for (double t : yticks) {
    const int y = static_cast<int>(std::lround(py(t)));
    cv::line(image, {plot.x, y}, {plot.x + plot.width, y}, grid, 1);
    const std::string s =
        log_y ? TickText(std::pow(10.0, t), std::pow(10.0, t)) : TickText(t, ystep);
    int base = 0;
    const cv::Size size = cv::getTextSize(s, kFont, kTickFont, 1, &base);
    cv::putText(image, s, {plot.x - size.width - 6, y + size.height / 2}, kFont, kTickFont, ink, 1,
                cv::LINE_AA);
  }

  // Items, clipped to the plot area.
  cv::Mat canvas = image(plot);
  const cv::Point offset(-plot.x, -plot.y);
  for (const Item& it : items_) {
    const cv::Scalar color = Bgr(it.color);
    switch (it.kind) {
      case Kind::kLine: {
        std::vector<cv::Point> pts;
        auto flush = [&] {
          if (pts.size() > 1) cv::polylines(canvas, pts, false, color, it.size, cv::LINE_AA);
          pts.clear();
        };
        for (size_t i = 0; i < std::min(it.x.size(), it.y.size()); ++i) {
          if (!std::isfinite(it.x[i]) || !std::isfinite(ty(it.y[i]))) {
            flush();
            continue;
          }
          pts.push_back(point(it.x[i], it.y[i]) + offset);
        }
        flush();
        break;
      }
      case Kind::kScatter:
        for (size_t i = 0; i < std::min(it.x.size(), it.y.size()); ++i) {
          if (!std::isfinite(it.x[i]) || !std::isfinite(ty(it.y[i]))) continue;
          const cv::Scalar c = i < it.colors.size() ? Bgr(it.colors[i]) : color;
          cv::circle(canvas, point(it.x[i], it.y[i]) + offset, it.size, c, cv::FILLED, cv::LINE_AA);
        }
        break;
      case Kind::kSegment:
        cv::line(canvas, point(it.x[0], it.y[0]) + offset, point(it.x[1], it.y[1]) + offset, color,
                 it.size, cv::LINE_AA);
        break;
      case Kind::kRect: {
        // On a log axis a bar's base (0) sits on the bottom edge; an empty bar is not drawn.
        if (log_y && std::max(it.y[0], it.y[1]) <= 0) break;
        const double y0 = log_y && it.y[0] <= 0 ? std::pow(10.0, yl) : it.y[0];
        const double y1 = log_y && it.y[1] <= 0 ? std::pow(10.0, yl) : it.y[1];
        const cv::Point a = point(it.x[0], y0) + offset, b = point(it.x[1], y1) + offset;
        cv::rectangle(canvas, a, b, color, cv::FILLED);
        cv::rectangle(canvas, a, b, Bgr(Darker(it.color)), 1);
        break;
      }
      case Kind::kVLine: {
        const int x = static_cast<int>(std::lround(px(it.x[0]))) - plot.x;
        cv::line(canvas, {x, 0}, {x, plot.height}, color, 1, cv::LINE_AA);
        break;
      }
      case Kind::kHLine: {
        const double t = ty(it.y[0]);
        if (!std::isfinite(t)) break;
        const int y = static_cast<int>(std::lround(py(t))) - plot.y;
        cv::line(canvas, {0, y}, {plot.width, y}, color, 1, cv::LINE_AA);
        break;
      }
      case Kind::kText:
        if (std::isfinite(ty(it.y[0]))) {
          cv::putText(canvas, it.label, point(it.x[0], it.y[0]) + offset, kFont, kTickFont, color,
                      1, cv::LINE_AA);
        }
        break;
    }
  }
  cv::rectangle(image, plot, ink, 1);

  // Title and axis labels.
  int base = 0;
  if (!options_.title.empty()) {
    const cv::Size s = cv::getTextSize(options_.title, kFont, kTitleFont, 2, &base);
    cv::putText(image, options_.title, {(w - s.width) / 2, 30}, kFont, kTitleFont, ink, 2,
                cv::LINE_AA);
  }
  if (!options_.x_label.empty()) {
    const cv::Size s = cv::getTextSize(options_.x_label, kFont, kLabelFont, 1, &base);
    cv::putText(image, options_.x_label, {plot.x + (plot.width - s.width) / 2, h - 15}, kFont,
                kLabelFont, ink, 1, cv::LINE_AA);
  }
  if (!options_.y_label.empty()) {
    // Drawn horizontally on a strip, then rotated to read bottom-up.
    const cv::Size s = cv::getTextSize(options_.y_label, kFont, kLabelFont, 1, &base);
    cv::Mat strip(s.height + base + 4, s.width + 4, CV_8UC3, cv::Scalar(255, 255, 255));
    cv::putText(strip, options_.y_label, {2, s.height + 2}, kFont, kLabelFont, ink, 1, cv::LINE_AA);
    cv::Mat rotated;
    cv::rotate(strip, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
    const int y0 = std::max(0, plot.y + (plot.height - rotated.rows) / 2);
    if (rotated.rows <= h - y0 && rotated.cols <= left) {
      rotated.copyTo(image(cv::Rect(4, y0, rotated.cols, rotated.rows)));
    }
  }

  // Legend: labelled items, top right inside the plot.
  std::vector<const Item*> legend;
  for (const Item& it : items_) {
    if (!it.label.empty() && it.kind != Kind::kText) legend.push_back(&it);
  }
  if (!legend.empty()) {
    int width = 0;
    for (const Item* it : legend) {
      width = std::max(width, cv::getTextSize(it->label, kFont, kTickFont, 1, &base).width);
    }
    const int row = 18, box_w = width + 44, box_h = row * static_cast<int>(legend.size()) + 8;
    const cv::Rect box(plot.x + plot.width - box_w - 8, plot.y + 8, box_w, box_h);
    cv::rectangle(image, box, cv::Scalar(255, 255, 255), cv::FILLED);
    cv::rectangle(image, box, cv::Scalar(180, 180, 180), 1);
    for (size_t i = 0; i < legend.size(); ++i) {
      const Item& it = *legend[i];
      const int y = box.y + 4 + row * static_cast<int>(i) + row / 2;
      const cv::Scalar c = Bgr(it.color);
      if (it.kind == Kind::kScatter) {
        cv::circle(image, {box.x + 18, y}, 4, c, cv::FILLED, cv::LINE_AA);
      } else if (it.kind == Kind::kRect) {
        cv::rectangle(image, {box.x + 8, y - 5}, {box.x + 28, y + 5}, c, cv::FILLED);
      } else {
        cv::line(image, {box.x + 6, y}, {box.x + 30, y}, c, 2, cv::LINE_AA);
      }
      cv::putText(image, it.label, {box.x + 36, y + 5}, kFont, kTickFont, ink, 1, cv::LINE_AA);
    }
  }
  return image;
}

void Figure::SavePng(const std::string& path) const {
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", Render(), png)) throw Error(path + ": PNG encoding failed");
  WriteFileAtomic(path, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

}  // namespace bodyspace::io
