#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>

#include "hw/robot_model.h"
#include "io/cell.h"

namespace bodyspace::hw::testing {

inline std::string ReferenceUrdf(const std::string& arm) {
  return (std::filesystem::path(io::DataDirectory()) / "reference_cell" / (arm + ".urdf")).string();
}

inline std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

inline void WriteText(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

// Uniform in [lower, upper] per joint.
inline Joints RandomJoints(const Joints& lower, const Joints& upper, std::mt19937_64* rng) {
  Joints q;
  for (int i = 0; i < 6; ++i)
    q[i] = std::uniform_real_distribution<double>(lower[i], upper[i])(*rng);
  return q;
}

inline double Deg(double degrees) { return degrees * M_PI / 180.0; }

// A fresh temporary directory removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() /
            ("bodyspace_hw_test_" + std::to_string(rd()) + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

}  // namespace bodyspace::hw::testing
