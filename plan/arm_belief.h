#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "hw/cell.h"
#include "io/arm_deviation.h"
#include "learn/body_model.h"
#include "plan/jaw_sensor.h"
#include "plan/tcp_sensor.h"

namespace bodyspace::plan {

// What a cell knows offline about where one arm's tool is, beside the learnt body model the
// internal simulation runs on: nothing here is the arm as built.
//  - calibration: the geometric deviations `bodyspace calibrate` identified from the tracker-
//    measured babbling log (MODELS_DIR/<arm>/calibration); without one, the description fitted
//    to the learnt body model (FitDescriptionToBody), so that verification and the jaws agree
//    with what the planner simulates;
//  - correction: a body model trained on the calibration's residual (MODELS_DIR/<arm>/
//    correction, `train-body --log calibration/residual.csv`), the learnt part of the belief;
//    loaded and reported, not yet used in the loop: verification can simulate only the
//    calibrated description, and the body-accuracy bench finds it gains under 5 %;
//  - error_bound: how far the belief may be from the arm (p99 of the calibration's residual on
//    the tracker log), the margin verification keeps where a hole or a grasp needs one.
struct ArmBelief {
  std::string source;  // "calibration+correction", "calibration" or "body model"
  io::ArmDeviation deviation;
  std::optional<learn::BodyModel> correction;
  double error_bound = 0.0;  // m
  bool measured = false;     // true: deviation from a calibration (closed loop on it)
};

// MODELS_DIR/<arm>/calibration and .../correction when present (nullopt without a calibration).
// Throws Error naming the artifact when one is there but broken or of another arm.
std::optional<ArmBelief> LoadArmBelief(const std::string& arm,
                                       const std::filesystem::path& arm_dir);

// The description's deviations that best reproduce `body` (its TCP and flange predictions at
// top-down configurations over the tray, the wrist turned around them), by the same
// identification as `bodyspace calibrate`. error_bound: the fit's p99 residual plus
// `body_error` (the body model's own held-out p99).
ArmBelief FitDescriptionToBody(const hw::Arm& described, const learn::BodyModel& body,
                               double body_error);

// The belief's view of the tool: the believed arm's kinematics plus the learnt correction.
// Closes PMP's loop the way a measured tool would, from what the cell knows offline.
class BeliefTcpSensor : public TcpSensor {
 public:
  BeliefTcpSensor(const hw::Arm& believed, const learn::BodyModel* correction)
      : arm_(believed), correction_(correction) {}
  Reading Measure(const hw::Joints& q) const override;

 private:
  const hw::Arm& arm_;
  const learn::BodyModel* correction_;  // not owned; may be null
};

// Jaw directions from an arm's kinematics (the believed arm's when planning).
class KinematicJawSensor : public JawSensor {
 public:
  explicit KinematicJawSensor(const hw::Arm& arm) : arm_(arm) {}
  double JawYaw(const hw::Joints& q) const override {
    const Eigen::Vector3d x = (arm_.world_from_base * arm_.model.BaseFromTcp(q)).linear().col(0);
    return std::atan2(x.y(), x.x());
  }

 private:
  const hw::Arm& arm_;
};

}  // namespace bodyspace::plan
