#include "hw/kinect_model.h"

#include <algorithm>

namespace bodyspace::hw {

bool KinectOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& field, double value, const std::string& rule) {
    if (error != nullptr) *error = field + " = " + std::to_string(value) + ": " + rule;
    return false;
  };
  if (!(axial_a >= 0.0)) return fail("axial_a", axial_a, "must be >= 0 m");
  if (!(axial_b >= 0.0)) return fail("axial_b", axial_b, "must be >= 0 1/m");
  if (!(axial_angle_c >= 0.0)) return fail("axial_angle_c", axial_angle_c, "must be >= 0");
  if (!(axial_angle_start > 0.0 && axial_angle_start < 0.5 * M_PI)) {
    return fail("axial_angle_start", axial_angle_start, "must be in (0, pi/2) rad");
  }
  if (!(lateral_sigma_px >= 0.0 && lateral_sigma_px < 10.0)) {
    return fail("lateral_sigma_px", lateral_sigma_px, "must be in [0, 10) px");
  }
  if (!(disparity_step_px >= 0.0 && disparity_step_px <= 1.0)) {
    return fail("disparity_step_px", disparity_step_px,
                "must be in [0, 1] px (0: no quantisation)");
  }
  if (!(baseline > 0.0 && baseline < 1.0)) return fail("baseline", baseline, "must be in (0, 1) m");
  if (!(max_incidence > 0.0 && max_incidence <= 0.5 * M_PI)) {
    return fail("max_incidence", max_incidence, "must be in (0, pi/2] rad");
  }
  if (!(min_depth >= 0.0)) return fail("min_depth", min_depth, "must be >= 0 m");
  if (!(max_depth > min_depth)) return fail("max_depth", max_depth, "must exceed min_depth");
  return true;
}

double KinectModel::AxialSigma(double z, double incidence) const {
  const KinectOptions& o = options_;
  double sigma = o.axial_a + o.axial_b * (z - o.axial_z0) * (z - o.axial_z0);
  if (incidence > o.axial_angle_start) {
    auto angular = [&](double theta) {
      const double t = std::min(theta, 0.5 * M_PI - 1e-3);
      return o.axial_angle_c / std::sqrt(z) * t * t / ((0.5 * M_PI - t) * (0.5 * M_PI - t));
    };
    sigma += angular(incidence) - angular(o.axial_angle_start);
  }
  return sigma;
}

double KinectModel::QuantiseDepth(double z) const {
  if (options_.disparity_step_px <= 0.0 || !(z > 0.0)) return z;
  const double scale = focal_px_ * options_.baseline;  // disparity (px) = scale / z
  const double steps = std::max(1.0, std::round(scale / z / options_.disparity_step_px));
  return scale / (steps * options_.disparity_step_px);
}

namespace {

// SplitMix64's finaliser (Steele, Lea & Flood 2014): a bijective 64-bit mix.
std::uint64_t Mix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

double ToUnit(std::uint64_t bits) {
  // 53 random bits in (0, 1): never exactly 0, so log() below stays finite.
  return (static_cast<double>(bits >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

}  // namespace

double PixelUniform(std::uint64_t seed, std::uint64_t pixel, std::uint32_t stream) {
  return ToUnit(Mix(Mix(seed) ^ (pixel * 0xD1B54A32D192ED03ull + stream)));
}

double PixelNormal(std::uint64_t seed, std::uint64_t pixel, std::uint32_t stream) {
  // Box-Muller from two independent uniforms of the pixel.
  const std::uint64_t base = Mix(Mix(seed) ^ (pixel * 0xD1B54A32D192ED03ull + stream * 2ull));
  const double u1 = ToUnit(base);
  const double u2 = ToUnit(Mix(base ^ 0xA0761D6478BD642Full));
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

}  // namespace bodyspace::hw
