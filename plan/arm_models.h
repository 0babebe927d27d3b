#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hw/cell.h"
#include "io/manifest.h"
#include "learn/body_model.h"
#include "learn/reward_field.h"
#include "learn/space_map.h"
#include "plan/arm_belief.h"
#include "plan/jaw_sensor.h"
#include "plan/tcp_sensor.h"

namespace bodyspace::plan {

// What one arm knows about itself and its space (the planner's "state space" in OMPL terms):
// its learnt body model, its learnt peripersonal space map and the reward field over that map.
// Nothing here is the arm's true kinematics.
struct ArmModels {
  std::string arm;  // name in the cell
  learn::BodyModel body;
  learn::SpaceMap map;
  learn::RewardField reward;
  // What the cell knows offline about where the tool is (calibration, correction, margins).
  ArmBelief belief;
};

// Where an arm's reward field comes from: the paper's formula over its map
// (learn::RewardField::Default) or a field learnt on that map (`bodyspace learn-reward`).
enum class RewardSource { kDefault, kLearnt };
const char* ToString(RewardSource source);
// "default" or "learnt"; throws Error naming the known ones otherwise.
RewardSource RewardSourceFromString(const std::string& name);

// The paper's default reward field for `arm` standing where the cell places it. Without a
// `belief` (no calibration), the description fitted to the body model, its error bound
// `body_error` (m, the body model's held-out p99) plus the fit's.
ArmModels MakeArmModels(const hw::Arm& arm, learn::BodyModel body, learn::SpaceMap map,
                        const learn::RewardOptions& reward = {},
                        std::optional<ArmBelief> belief = std::nullopt, double body_error = 1e-3);

// The learnt reward field ARM_DIR/reward (a reward-field artifact) of `arm`, checked against the
// space map ARM_DIR/space it must have been learnt on (`map`, already loaded from there): the
// same neuron count and the digest of that map artifact's manifest. Throws Error naming the arm
// and the paths when the field is missing, broken or learnt on another map.
// `manifest` receives the field's manifest when not null.
learn::RewardField LoadLearntReward(const std::string& arm, const std::filesystem::path& arm_dir,
                                    const learn::SpaceMap& map, io::Manifest* manifest = nullptr);

// Loads MODELS_DIR/<arm>/body (a body-model artifact) and MODELS_DIR/<arm>/space (a space-map
// artifact) for every arm of the cell, in the cell's order, and the arm's belief
// (LoadArmBelief: MODELS_DIR/<arm>/calibration and .../correction when present); with
// RewardSource::kLearnt also MODELS_DIR/<arm>/reward (LoadLearntReward), otherwise the default
// field with `reward`. Throws Error naming the missing or broken artifact and the arm.
std::vector<ArmModels> LoadArmModels(const hw::Cell& cell, const std::filesystem::path& models_dir,
                                     const learn::RewardOptions& reward = {},
                                     RewardSource source = RewardSource::kDefault);

// The cell as the planner sees it: every arm's learnt models, its belief about where the tool
// is (plan/arm_belief.h) and the believed cell built from it. Nothing here reads the arms as
// built: PMP's loop is closed on the belief where a calibration measured it (open on the
// body model otherwise, the paper's internal simulation), the jaws turn on the believed
// kinematics, and programs are verified on the believed cell with the belief's margins.
// Owns the sensors and the believed cell; the cell and the models must outlive it.
class PlanningSpace {
 public:
  // `models` in the cell's arm order. With `closed_loop` false PMP runs on the model alone.
  PlanningSpace(const hw::Cell& cell, const std::vector<ArmModels>& models,
                bool closed_loop = true);

  const hw::Cell& cell() const { return cell_; }
  // The cell with each arm as the planner believes it built (Cell::Believed).
  const hw::Cell& believed_cell() const { return *believed_; }
  // The largest error bound of the arms' beliefs (m): verification's margin.
  double belief_error() const;
  int num_arms() const { return static_cast<int>(models_.size()); }
  const ArmModels& models(int arm) const { return models_[arm]; }
  const hw::Arm& arm(int arm) const { return cell_.arms()[arm]; }
  // nullptr when planning open loop.
  const TcpSensor* sensor(int arm) const { return sensors_[arm].get(); }
  // Which way the jaws open (turning j6 to clear the neighbours of a part or hole).
  const JawSensor& jaw_sensor(int arm) const { return *jaw_sensors_[arm]; }

 private:
  const hw::Cell& cell_;
  const std::vector<ArmModels>& models_;
  std::unique_ptr<hw::Cell> believed_;
  std::vector<std::unique_ptr<TcpSensor>> sensors_;
  std::vector<std::unique_ptr<JawSensor>> jaw_sensors_;
};

}  // namespace bodyspace::plan
