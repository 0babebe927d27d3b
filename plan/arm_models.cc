#include "plan/arm_models.h"

#include <map>

#include "io/error.h"
#include "io/manifest.h"
#include "io/reward_field_format.h"
#include "learn/space_stage.h"

namespace bodyspace::plan {

const char* ToString(RewardSource source) {
  switch (source) {
    case RewardSource::kDefault:
      return "default";
    case RewardSource::kLearnt:
      return "learnt";
  }
  return "unknown";
}

RewardSource RewardSourceFromString(const std::string& name) {
  if (name == "default") return RewardSource::kDefault;
  if (name == "learnt") return RewardSource::kLearnt;
  throw Error("unknown reward source '" + name + "' (known: default, learnt)");
}

learn::RewardField LoadLearntReward(const std::string& arm, const std::filesystem::path& arm_dir,
                                    const learn::SpaceMap& map, io::Manifest* manifest_out) {
  const std::filesystem::path dir = arm_dir / "reward";
  const std::filesystem::path space = arm_dir / "space";
  const std::string again = "; run `bodyspace learn-reward` again";
  std::error_code ec;
  if (!std::filesystem::exists(dir, ec)) {
    throw Error("arm " + arm + ": no learnt reward field at " + dir.string() +
                " (learn one with `bodyspace learn-reward`)");
  }
  io::Manifest manifest;
  Eigen::VectorXd values;
  try {
    values = io::ReadRewardFieldArtifact(dir, &manifest);
  } catch (const Error& e) {
    throw Error("arm " + arm + ": reward field " + dir.string() + ": " + e.what() +
                " (learn it again with `bodyspace learn-reward`)");
  }
  // A field is a value per neuron of one map: on another map its rows reward other places,
  // even when the counts happen to agree, hence the digest as well as the count.
  if (values.size() != map.num_neurons()) {
    throw Error("arm " + arm + ": reward field " + dir.string() + " has " +
                std::to_string(values.size()) + " neurons but the space map " + space.string() +
                " has " + std::to_string(map.num_neurons()) + ": it was learnt on another map" +
                again);
  }
  const nlohmann::json& metrics = manifest.metrics;
  const char* key = "space_map_manifest_sha256";
  if (!metrics.contains(key) || !metrics[key].is_string()) {
    throw Error("arm " + arm + ": reward field " + dir.string() + ": metrics." + key +
                " missing, so nothing says which space map it was learnt on" + again);
  }
  const std::string recorded = metrics[key].get<std::string>();
  const std::string current = io::ArtifactManifestSha256(space);
  if (recorded != current) {
    throw Error("arm " + arm + ": reward field " + dir.string() +
                " was learnt on another map: it records space map manifest " + recorded + " but " +
                (space / io::kManifestFileName).string() + " is " + current + again);
  }
  if (manifest_out != nullptr) *manifest_out = std::move(manifest);
  return learn::RewardField(std::move(values));
}

ArmModels MakeArmModels(const hw::Arm& arm, learn::BodyModel body, learn::SpaceMap map,
                        const learn::RewardOptions& reward, std::optional<ArmBelief> belief,
                        double body_error) {
  ArmModels m;
  m.arm = arm.name();
  m.belief = belief ? std::move(*belief) : FitDescriptionToBody(arm, body, body_error);
  m.body = std::move(body);
  m.map = std::move(map);
  // The reward prefers the arm's own side: the y of its base in the world.
  m.reward = learn::RewardField::Default(m.map, arm.world_from_base.translation().y(), reward);
  return m;
}

std::vector<ArmModels> LoadArmModels(const hw::Cell& cell, const std::filesystem::path& models_dir,
                                     const learn::RewardOptions& reward, RewardSource source) {
  std::vector<ArmModels> models;
  for (const hw::Arm& arm : cell.arms()) {
    const std::filesystem::path dir = models_dir / arm.name();
    learn::BodyModel body;
    learn::SpaceMap map;
    try {
      body = learn::BodyModel::Load(dir / "body");
    } catch (const Error& e) {
      throw Error("arm " + arm.name() + ": body model " + (dir / "body").string() + ": " +
                  e.what() + " (train it with `bodyspace train-body`)");
    }
    try {
      map = learn::LoadSpaceMapArtifact((dir / "space").string()).map;
    } catch (const Error& e) {
      throw Error("arm " + arm.name() + ": space map " + (dir / "space").string() + ": " +
                  e.what() + " (train it with `bodyspace train-space`)");
    }
    if (!body.arm().empty() && body.arm() != arm.name()) {
      throw Error("arm " + arm.name() + ": " + (dir / "body").string() + " is the body model of " +
                  body.arm());
    }
    // The body model's held-out error, when its artifact records it.
    double body_error = 1e-3;
    if (std::filesystem::is_directory(dir / "body")) {
      const io::Manifest bm = io::ReadAndVerifyArtifact(dir / "body", "body-model");
      if (bm.metrics.contains("test_p99_mm") && bm.metrics["test_p99_mm"].is_number()) {
        body_error = bm.metrics["test_p99_mm"].get<double>() * 1e-3;
      }
    }
    ArmModels m = MakeArmModels(arm, std::move(body), std::move(map), reward,
                                LoadArmBelief(arm.name(), dir), body_error);
    if (source == RewardSource::kLearnt) m.reward = LoadLearntReward(arm.name(), dir, m.map);
    models.push_back(std::move(m));
  }
  return models;
}

PlanningSpace::PlanningSpace(const hw::Cell& cell, const std::vector<ArmModels>& models,
                             bool closed_loop)
    : cell_(cell), models_(models) {
  Require(models.size() == cell.arms().size(), "PlanningSpace",
          "one ArmModels per arm of the cell");
  std::map<std::string, io::ArmDeviation> believed;
  for (std::size_t a = 0; a < models.size(); ++a) {
    Require(models[a].arm == cell.arms()[a].name(), "PlanningSpace", "models in the cell's order");
    believed[models[a].arm] = models[a].belief.deviation;
  }
  believed_ = std::make_unique<hw::Cell>(cell.Believed(believed));
  for (std::size_t a = 0; a < models.size(); ++a) {
    const ArmBelief& b = models[a].belief;
    const hw::Arm& arm = believed_->true_arms()[a];
    // A belief fitted to the body model would only echo it: the loop stays open there. The
    // loop closes on the calibrated description alone, the kinematics verification simulates:
    // a learnt correction the simulator cannot add would let the two disagree by its size.
    const bool close = closed_loop && b.measured;
    sensors_.push_back(close ? std::make_unique<BeliefTcpSensor>(arm, nullptr) : nullptr);
    jaw_sensors_.push_back(std::make_unique<KinematicJawSensor>(arm));
  }
}

double PlanningSpace::belief_error() const {
  double e = 0.0;
  for (const ArmModels& m : models_) e = std::max(e, m.belief.error_bound);
  return e;
}

}  // namespace bodyspace::plan
