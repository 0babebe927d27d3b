#include "plan/kdl_kinematics.h"

#include <urdf_parser/urdf_parser.h>

#include <fstream>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>
#include <limits>
#include <sstream>
#include <vector>

#include "hw/kinematic_calibration.h"
#include "hw/reachability.h"
#include "io/atomic_file.h"
#include "io/error.h"

// Orocos KDL is a baseline x86-64 library with Eigen inside (CMakeLists.txt: the ISA firewall).
// This file uses it only through its out-of-line constructors and destructors, so KDL's Eigen heap
// blocks are allocated and freed by KDL's own (baseline) Eigen; the one Eigen type handed to it,
// the LMA solver's weights by reference, has the same layout in both worlds.
static_assert(sizeof(Eigen::Matrix<double, 6, 1>) == 48 &&
                  alignof(Eigen::Matrix<double, 6, 1>) <= 16,
              "KDL's Matrix<double, 6, 1> must have its baseline layout");

namespace bodyspace::plan {
namespace {

KDL::Frame ToKdl(const urdf::Pose& pose) {
  return KDL::Frame(
      KDL::Rotation::Quaternion(pose.rotation.x, pose.rotation.y, pose.rotation.z, pose.rotation.w),
      KDL::Vector(pose.position.x, pose.position.y, pose.position.z));
}

Eigen::Isometry3d ToEigen(const KDL::Frame& f) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) t.linear()(r, c) = f.M(r, c);
    t.translation()[r] = f.p[r];
  }
  return t;
}

// Van der Corput radical inverse (the Halton sequence's coordinates).
double RadicalInverse(unsigned n, unsigned base) {
  double inv = 1.0 / base, f = inv, r = 0.0;
  for (; n > 0; n /= base, f *= inv) r += f * (n % base);
  return r;
}

// The chain from the URDF's root to `tcp`, every joint on the way (fixed ones as KDL::Joint::None),
// as kdl_parser builds it: segment origin = the joint's origin, axis rotated into the parent.
KDL::Chain ChainFromUrdf(const std::string& xml, const std::string& path) {
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(xml);
  if (!model) throw Error(path + ": urdfdom cannot parse the robot description");
  const urdf::LinkConstSharedPtr root = model->getRoot();
  const urdf::LinkConstSharedPtr tcp = model->getLink("tcp");
  if (!root || !tcp) throw Error(path + ": no root link or no link called 'tcp'");
  std::vector<urdf::JointConstSharedPtr> joints;
  for (urdf::LinkConstSharedPtr link = tcp; link != root;) {
    const urdf::JointConstSharedPtr joint = link->parent_joint;
    if (!joint) throw Error(path + ": link '" + link->name + "' is not connected to the root");
    joints.push_back(joint);
    link = model->getLink(joint->parent_link_name);
    if (!link) throw Error(path + ": joint '" + joint->name + "' names an unknown parent");
  }
  KDL::Chain chain;
  int revolute = 0;
  for (auto it = joints.rbegin(); it != joints.rend(); ++it) {
    const urdf::Joint& j = **it;
    const KDL::Frame origin = ToKdl(j.parent_to_joint_origin_transform);
    KDL::Joint joint(j.name + "_fixed", KDL::Joint::None);
    if (j.type == urdf::Joint::REVOLUTE) {
      const KDL::Vector axis(j.axis.x, j.axis.y, j.axis.z);
      joint = KDL::Joint(j.name, origin.p, origin.M * axis, KDL::Joint::RotAxis);
      ++revolute;
    } else if (j.type != urdf::Joint::FIXED) {
      throw Error(path + ": joint '" + j.name + "' is neither revolute nor fixed");
    }
    chain.addSegment(KDL::Segment(j.child_link_name, joint, origin));
  }
  if (revolute != hw::RobotModel::kNumJoints) {
    throw Error(path + ": the chain to 'tcp' has " + std::to_string(revolute) +
                " revolute joints, 6 expected");
  }
  return chain;
}

}  // namespace

bool KdlIkOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (!(position_tolerance > 0.0 && position_tolerance <= 0.01)) {
    return fail("position_tolerance: must be in (0, 0.01] m, got " +
                std::to_string(position_tolerance));
  }
  if (!(axis_tolerance > 0.0 && axis_tolerance <= 0.1)) {
    return fail("axis_tolerance: must be in (0, 0.1] rad, got " + std::to_string(axis_tolerance));
  }
  if (max_iterations < 1) return fail("max_iterations: must be >= 1");
  if (restarts < 0) return fail("restarts: must be >= 0");
  if (!(axis_weight > 0.0)) return fail("axis_weight: must be > 0 m/rad");
  if (!(table_clearance >= 0.0)) return fail("table_clearance: must be >= 0 m");
  return true;
}

const char* ToString(KdlIkStatus status) {
  switch (status) {
    case KdlIkStatus::kSolved:
      return "solved";
    case KdlIkStatus::kNotConverged:
      return "not-converged";
    case KdlIkStatus::kOutOfRange:
      return "out-of-range";
    case KdlIkStatus::kOnlyInTable:
      return "only-in-table";
    case KdlIkStatus::kInvalidOptions:
      return "invalid-options";
  }
  return "unknown";
}

struct KdlArm::Solvers {
  KDL::Chain chain;
  std::unique_ptr<KDL::ChainFkSolverPos_recursive> fk;
  std::unique_ptr<KDL::ChainIkSolverPos_LMA> ik;
};

KdlArm::KdlArm(const hw::Arm& arm, const KdlIkOptions& options)
    : arm_(arm), options_(options), solvers_(std::make_unique<Solvers>()) {
  std::string error;
  if (!options.IsValid(&error)) throw Error("KdlIkOptions: " + error);
  // An arm as built has no file of its own: its geometry folded into its description's URDF
  // (rigid; KDL has no joint compliance).
  // Its base error is in the arm's placement already, not in the chain.
  const std::string& source = arm.model.source();
  std::string xml;
  if (arm.as_built && arm.description.deviation) {
    io::ArmDeviation chain = *arm.description.deviation;
    chain.base = {};
    xml = hw::CalibratedUrdf(source, chain);
  } else {
    xml = io::ReadFile(source);
  }
  solvers_->chain = ChainFromUrdf(xml, source);
  solvers_->fk = std::make_unique<KDL::ChainFkSolverPos_recursive>(solvers_->chain);
  // Task-space weights: position (m), tilt of the tool axis about base x and y (the base's z is
  // the world's: cells place bases by position and yaw), and 0 about z: the yaw is free.
  Eigen::Matrix<double, 6, 1> weights;
  weights << 1.0, 1.0, 1.0, options.axis_weight, options.axis_weight, 0.0;
  const double eps = 0.01 * std::pow(options.position_tolerance, 2);
  solvers_->ik = std::make_unique<KDL::ChainIkSolverPos_LMA>(solvers_->chain, weights, eps,
                                                             options.max_iterations);
}

KdlArm::~KdlArm() = default;

const KDL::Chain& KdlArm::chain() const { return solvers_->chain; }

Eigen::Isometry3d KdlArm::BaseFromTcp(const hw::Joints& q) const {
  KDL::JntArray jq(hw::RobotModel::kNumJoints);
  for (int i = 0; i < hw::RobotModel::kNumJoints; ++i) jq(i) = q[i];
  KDL::Frame f;
  solvers_->fk->JntToCart(jq, f);
  return ToEigen(f);
}

Eigen::Vector3d KdlArm::TcpInWorld(const hw::Joints& q) const {
  return arm_.world_from_base * BaseFromTcp(q).translation();
}

KdlIkResult KdlArm::SolveTopDown(const Eigen::Vector3d& tcp_in_world,
                                 const std::optional<hw::Joints>& seed) const {
  KdlIkResult result;
  const hw::Joints& lo = arm_.work_lower();
  const hw::Joints& hi = arm_.work_upper();
  const hw::Joints mid = 0.5 * (lo + hi);
  const Eigen::Vector3d target = arm_.world_from_base.inverse() * tcp_in_world;
  const Eigen::Vector3d down =
      arm_.world_from_base.linear().transpose() * Eigen::Vector3d(0, 0, -1);
  // j1 aimed at the target (both reference arms turn about base z through the origin).
  hw::Joints aimed = mid;
  aimed[0] = std::clamp(std::atan2(target.y(), target.x()), lo[0], hi[0]);
  const int total = (seed ? 1 : 0) + 1 + options_.restarts;
  const hw::Box table = hw::TableBox(arm_.tray);
  double best = std::numeric_limits<double>::infinity();
  bool out_of_range = false, in_table = false;
  KDL::JntArray q_init(6), q_out(6);
  for (int s = 0; s < total; ++s) {
    const int k = s - (seed ? 1 : 0);
    hw::Joints q0 = mid;
    if (seed && s == 0) {
      q0 = *seed;
    } else if (k == 0) {
      q0 = aimed;
    } else {
      static constexpr unsigned kBases[5] = {2, 3, 5, 7, 11};
      for (int i = 0; i < 5; ++i) q0[i] = lo[i] + RadicalInverse(k, kBases[i]) * (hi[i] - lo[i]);
    }
    // The goal's yaw is the start's: LMA ignores the error about z, and a goal near the start's
    // orientation keeps the rotation error's x and y the tilt alone.
    const Eigen::Matrix3d r0 = BaseFromTcp(q0).linear();
    Eigen::Vector3d x = r0.col(0) - r0.col(0).dot(down) * down;
    if (x.norm() < 1e-6) x = down.unitOrthogonal();
    x.normalize();
    const Eigen::Vector3d y = down.cross(x);
    KDL::Rotation goal_r(x.x(), y.x(), down.x(), x.y(), y.y(), down.y(), x.z(), y.z(), down.z());
    const KDL::Frame goal(goal_r, KDL::Vector(target.x(), target.y(), target.z()));
    for (int i = 0; i < 6; ++i) q_init(i) = q0[i];
    solvers_->ik->CartToJnt(q_init, goal, q_out);
    result.iterations += solvers_->ik->lastNrOfIter;
    ++result.starts;
    hw::Joints q;
    for (int i = 0; i < 6; ++i) {
      // Revolute joints: the angle within the range, if one of q + 2 pi k is.
      double v = q_out(i);
      for (int turn = -2; turn <= 2; ++turn) {
        const double w = q_out(i) + 2 * M_PI * turn;
        if (w >= lo[i] - 1e-9 && w <= hi[i] + 1e-9) {
          v = w;
          break;
        }
      }
      q[i] = v;
    }
    const Eigen::Isometry3d t = BaseFromTcp(q);
    const double position_error = (t.translation() - target).norm();
    const double axis_error =
        std::atan2(t.linear().col(2).cross(down).norm(), t.linear().col(2).dot(down));
    const double cost = position_error + options_.axis_weight * axis_error;
    const bool converged =
        position_error <= options_.position_tolerance && axis_error <= options_.axis_tolerance;
    const bool in_range = arm_.WithinWorkingRange(q, 1e-9);
    bool clear = true;
    if (converged && in_range && options_.check_table) {
      clear = hw::TableClearance(arm_.model, arm_.world_from_base, table, q) >=
              options_.table_clearance;
      // The yaw is free: another j6 may swing the fingers clear of the table's edge.
      for (int turn = 0; turn < 12 && !clear; ++turn) {
        hw::Joints p = q;
        p[5] = lo[5] + (turn + 0.5) / 12 * (hi[5] - lo[5]);
        if (hw::TableClearance(arm_.model, arm_.world_from_base, table, p) >=
            options_.table_clearance) {
          q = p, clear = true;
        }
      }
    }
    if (converged && in_range && clear) {
      result.status = KdlIkStatus::kSolved;
      result.q = q;
      result.position_error = position_error;
      result.axis_error = axis_error;
      return result;
    }
    out_of_range = out_of_range || (converged && !in_range);
    in_table = in_table || (converged && in_range && !clear);
    if (cost < best) {
      best = cost;
      result.q = q;
      result.position_error = position_error;
      result.axis_error = axis_error;
    }
  }
  result.status = in_table       ? KdlIkStatus::kOnlyInTable
                  : out_of_range ? KdlIkStatus::kOutOfRange
                                 : KdlIkStatus::kNotConverged;
  return result;
}

}  // namespace bodyspace::plan
