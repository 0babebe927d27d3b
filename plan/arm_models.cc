#include "plan/arm_models.h"

#include "io/error.h"
#include "learn/space_stage.h"

namespace bodyspace::plan {

ArmModels MakeArmModels(const hw::Arm& arm, learn::BodyModel body, learn::SpaceMap map,
                        const learn::RewardOptions& reward) {
  ArmModels m;
  m.arm = arm.name();
  m.body = std::move(body);
  m.map = std::move(map);
  // The reward prefers the arm's own side: the y of its base in the world.
  m.reward = learn::RewardField::Default(m.map, arm.world_from_base.translation().y(), reward);
  return m;
}

std::vector<ArmModels> LoadArmModels(const hw::Cell& cell, const std::filesystem::path& models_dir,
                                     const learn::RewardOptions& reward) {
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
    models.push_back(MakeArmModels(arm, std::move(body), std::move(map), reward));
  }
  return models;
}

PlanningSpace::PlanningSpace(const hw::Cell& cell, const std::vector<ArmModels>& models,
                             bool closed_loop)
    : cell_(cell), models_(models) {
  Require(models.size() == cell.arms().size(), "PlanningSpace",
          "one ArmModels per arm of the cell");
  for (std::size_t a = 0; a < models.size(); ++a) {
    Require(models[a].arm == cell.arms()[a].name(), "PlanningSpace", "models in the cell's order");
    sensors_.push_back(closed_loop ? std::make_unique<SimulatedTcpSensor>(cell.arms()[a])
                                   : nullptr);
    jaw_sensors_.push_back(std::make_unique<SimulatedJawSensor>(cell.arms()[a]));
  }
}

}  // namespace bodyspace::plan
