#pragma once

#include <cmath>
#include <cstdint>
#include <string>

namespace bodyspace::hw {

// The error model of a Kinect v1 / PrimeSense structured-light depth camera, after Nguyen,
// Izadi & Lovell, "Modeling Kinect sensor noise for improved 3D reconstruction and tracking"
// (3DIMPVT 2012), and the sensor's geometry (../shared/reference/cell.md, "Camera").
struct KinectOptions {
  // Axial noise sigma_z = a + b (z - z0)^2 (m) for incidence up to `angle_start`; beyond it
  // Nguyen's angular term c / sqrt(z) * theta^2 / (pi/2 - theta)^2 is added, taken relative to
  // its value at angle_start so that sigma_z stays continuous.
  double axial_a = 0.0012;                // m
  double axial_b = 0.0019;                // 1/m
  double axial_z0 = 0.4;                  // m
  double axial_angle_c = 0.0001;          // m^1.5
  double axial_angle_start = M_PI / 3.0;  // rad (60 deg)
  // Lateral noise: the depth of a pixel is sampled at a position jittered by this sigma (px)
  // in u and v, which frays depth edges the way the sensor's correlation window does.
  double lateral_sigma_px = 0.8;
  // Disparity is reported in steps of 1/8 px; with the baseline this makes depth steps of
  // z^2 * step / (f * b): 2.9 mm at 0.95 m with f = 525 px.
  double disparity_step_px = 0.125;
  double baseline = 0.075;  // m, IR projector to IR camera, along the image's +x axis
  // No data where the surface is seen more obliquely than this (rad, 80 deg).
  double max_incidence = 80.0 * M_PI / 180.0;
  double min_depth = 0.4;  // m, nearer surfaces give no data
  double max_depth = 4.0;  // m, farther ones neither
  // No data where the projector's pattern cannot reach the surface.
  bool projector_shadow = true;

  bool IsValid(std::string* error) const;
};

class KinectModel {
 public:
  // `focal_px`: the depth camera's focal length (fx), which sets the disparity scale.
  KinectModel(const KinectOptions& options, double focal_px)
      : options_(options), focal_px_(focal_px) {}

  const KinectOptions& options() const { return options_; }
  // Axial standard deviation (m) at depth z (m) and incidence angle theta (rad).
  double AxialSigma(double z, double incidence) const;
  // The depth reported after quantising the disparity f b / z to disparity_step_px.
  double QuantiseDepth(double z) const;
  // The depth step (m) between neighbouring disparity levels at depth z.
  double QuantisationStep(double z) const {
    return z * z * options_.disparity_step_px / (focal_px_ * options_.baseline);
  }
  // The standard deviation of reported depth on a flat surface facing the camera, sigma_z with
  // the quantiser's uniform error (step^2 / 12) added: what a test measures on a plane.
  double ExpectedPlaneSigma(double z) const {
    const double s = AxialSigma(z, 0.0), q = QuantisationStep(z);
    return std::sqrt(s * s + q * q / 12.0);
  }

 private:
  KinectOptions options_;
  double focal_px_;
};

// Counter-based random numbers: the value for (seed, pixel, stream) does not depend on the
// order pixels are visited, so a frame is the same for a seed whatever the tiling.
double PixelUniform(std::uint64_t seed, std::uint64_t pixel, std::uint32_t stream);  // (0, 1)
double PixelNormal(std::uint64_t seed, std::uint64_t pixel, std::uint32_t stream);   // N(0, 1)

}  // namespace bodyspace::hw
