#pragma once

#include <Eigen/Core>
#include <istream>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace bodyspace::io {

// The columns of babble.csv, in order.
inline constexpr const char* kBabbleColumns =
    "t,q1,q2,q3,q4,q5,q6,tcp_x,tcp_y,tcp_z,flange_x,flange_y,flange_z";

// A motor babbling log: one row per sample, in time order. Time in s, joint angles in rad,
// positions in m in the world frame.
struct BabbleLog {
  Eigen::VectorXd t;
  Eigen::Matrix<double, Eigen::Dynamic, 6> q;
  Eigen::Matrix<double, Eigen::Dynamic, 3> tcp;
  Eigen::Matrix<double, Eigen::Dynamic, 3> flange;

  int size() const { return static_cast<int>(t.size()); }
  void Resize(int n);
};

// Joint bounds a log must respect (rad); a reader given them rejects rows outside.
struct JointBounds {
  Eigen::Matrix<double, 6, 1> lower;
  Eigen::Matrix<double, 6, 1> upper;
};

// Validates header (exact column names), column count per row, numbers, NaN/Inf, time order,
// joint values (|q| <= 2 pi always; within `bounds` when given), positions (|x| <= 10 m).
// Errors name `source` and the line.
BabbleLog ReadBabbleLog(const std::string& path,
                        const std::optional<JointBounds>& bounds = std::nullopt);
BabbleLog ReadBabbleLog(std::istream& in, const std::string& source,
                        const std::optional<JointBounds>& bounds = std::nullopt);
void WriteBabbleLog(const std::string& path, const BabbleLog& log);  // atomic
// A babble artifact (its manifest verified, `arm` from its metrics) or a bare babble.csv.
BabbleLog ReadBabbleInput(const std::string& path, std::string* arm = nullptr);
void WriteBabbleLog(std::ostream& out, const BabbleLog& log);

}  // namespace bodyspace::io
