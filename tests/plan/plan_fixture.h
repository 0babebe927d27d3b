#pragma once

// Small but adequate learnt models for the planner tests, trained once per test process and
// cached under the build tree (every TEST runs as its own process under ctest, so without the
// cache each would pay for babbling and training again).

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>

#include "datasets/babbler.h"
#include "hw/cell.h"
#include "hw/kinematic_calibration.h"
#include "io/atomic_file.h"
#include "io/body_model_format.h"
#include "io/json_fields.h"
#include "io/manifest.h"
#include "io/reward_field_format.h"
#include "io/sha256.h"
#include "io/space_map_format.h"
#include "learn/body_training.h"
#include "learn/space_training.h"
#include "plan/arm_models.h"

namespace bodyspace::plan::testing {

inline std::filesystem::path ModelCacheDir() {
#ifdef BODYSPACE_TEST_BIN_DIR
  return std::filesystem::path(BODYSPACE_TEST_BIN_DIR) / ".." / "plan_test_models";
#else
  return std::filesystem::temp_directory_path() / "bodyspace_plan_test_models";
#endif
}

// The models of one arm: babbling 5000 samples, a 20-20 network for 80 epochs (millimetres off;
// PMP's closed loop corrects), a paper-GNG map of the babbled TCPs.
// The cache is keyed by what the models depend on: the arm, where it stands, its ranges and the
// training recipe (`recipe`), so cells that share an arm share its models.
// An exclusive lock on the cache while one process looks up or trains an arm's models: ctest
// runs the planner tests in parallel, and without it every process that starts on a cold
// cache trains the same models at the same time.
class CacheLock {
 public:
  explicit CacheLock(const std::filesystem::path& dir) {
    std::filesystem::create_directories(dir);
    fd_ = ::open((dir / ".lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ >= 0) ::flock(fd_, LOCK_EX);
  }
  ~CacheLock() {
    if (fd_ >= 0) ::close(fd_);  // releases the lock
  }
  CacheLock(const CacheLock&) = delete;
  CacheLock& operator=(const CacheLock&) = delete;

 private:
  int fd_ = -1;
};

inline ArmModels TrainArmModels(const hw::Arm& arm, const hw::Cell& cell,
                                const std::string& recipe) {
  const CacheLock lock(ModelCacheDir());
  std::ostringstream key;
  key.precision(9);
  key << recipe << arm.name() << arm.description.base_position.transpose()
      << arm.description.base_yaw << arm.work_lower().transpose() << arm.work_upper().transpose();
  // The models are learnt from the arm as built, so its deviations are part of the key.
  if (arm.description.deviation) key << io::ArmDeviationToJson(*arm.description.deviation).dump();
  const std::filesystem::path dir =
      ModelCacheDir() / (arm.name() + "_" + io::Sha256Hex(key.str()).substr(0, 12));
  const std::filesystem::path body_file = dir / "body.json";
  const std::filesystem::path map_dir = dir / "space";
  const std::filesystem::path deviation_file = dir / "deviation.json";
  const std::filesystem::path correction_file = dir / "correction.json";
  const std::filesystem::path bound_file = dir / "bound.json";
  if (std::filesystem::exists(body_file) && std::filesystem::exists(map_dir / "edges.mtx") &&
      std::filesystem::exists(bound_file)) {
    try {
      ArmBelief belief;
      belief.source = "calibration+correction";
      belief.measured = true;
      belief.deviation = io::ArmDeviationFromJson(
          io::JsonFields(io::ReadJsonFile(deviation_file.string()), deviation_file.string()));
      belief.correction = learn::BodyModel::Load(correction_file);
      belief.error_bound = io::ReadJsonFile(bound_file.string()).at("p99_m").get<double>();
      return MakeArmModels(arm, learn::BodyModel::Load(body_file),
                           learn::SpaceMap::FromFiles(io::ReadSpaceMapFiles(map_dir)), {},
                           std::move(belief));
    } catch (const std::exception&) {
      // A broken cache is retrained.
    }
  }
  datasets::BabbleOptions b;
  b.arm = arm.name();
  b.samples = 5000;
  b.show_progress = false;
  io::BabbleLog log;
  if (!datasets::RunBabble(cell, b, &log).IsSuccess()) throw std::runtime_error("babble failed");
  learn::TrainBodyOptions t;
  t.hidden = {20, 20};
  t.restarts = 1;
  t.lm.max_epochs = 80;
  t.threads = 1;
  t.show_progress = false;
  learn::BodyModel body;
  const auto s = learn::RunTrainBody(t, log, arm.name(), &body);
  if (!s.ok()) throw std::runtime_error("train-body failed: " + s.BriefReport());
  learn::SpaceTrainingOptions so;
  so.show_progress = false;
  learn::Points3 points = log.tcp;
  learn::SpaceMap map;
  const auto ss = learn::RunSpaceTraining(so, points, &map);
  if (!ss.IsUsable()) throw std::runtime_error("train-space failed: " + ss.BriefReport());
  // What the cell knows of the arm as built: a calibration from the same log and a small
  // network on its residual, as `bodyspace calibrate` and `train-body --hidden 16,16` make them.
  const hw::CalibrationSummary calibration = hw::CalibrateArm(arm, log);
  const hw::Arm calibrated = hw::ApplyDeviation(arm, calibration.deviation);
  learn::TrainBodyOptions ct = t;
  ct.hidden = {16, 16};
  ct.lm.max_epochs = 60;
  learn::BodyModel correction;
  const auto cs =
      learn::RunTrainBody(ct, hw::ResidualLog(calibrated, log), arm.name(), &correction);
  if (!cs.ok()) throw std::runtime_error("correction failed: " + cs.BriefReport());
  ArmBelief belief;
  belief.source = "calibration+correction";
  belief.measured = true;
  belief.deviation = calibration.deviation;
  belief.error_bound = calibration.after.p99;
  belief.correction = correction;
  std::filesystem::create_directories(map_dir);
  io::WriteBodyModel(body_file.string(), body.ToData());
  io::WriteSpaceMapFiles(map_dir, map.ToFiles());
  io::WriteFileAtomic(deviation_file, io::ArmDeviationToJson(belief.deviation).dump(2));
  io::WriteBodyModel(correction_file.string(), correction.ToData());
  io::WriteFileAtomic(bound_file, nlohmann::json{{"p99_m", belief.error_bound}}.dump());
  return MakeArmModels(arm, std::move(body), std::move(map), {}, std::move(belief));
}

inline std::vector<ArmModels> CellModels(const hw::Cell& cell, const std::string& recipe = "v4") {
  std::vector<ArmModels> models;
  for (const hw::Arm& arm : cell.arms()) models.push_back(TrainArmModels(arm, cell, recipe));
  return models;
}

// MODELS_DIR as `bodyspace plan` reads it: <arm>/body (weights file) and <arm>/space (artifact).
inline void WriteModelsDir(const std::filesystem::path& dir, const std::vector<ArmModels>& models) {
  for (const ArmModels& m : models) {
    std::filesystem::create_directories(dir / m.arm);
    io::WriteBodyModel((dir / m.arm / "body").string(), m.body.ToData());
    io::ArtifactWriter writer(dir / m.arm / "space", io::kSpaceMapKind, false);
    io::WriteSpaceMapFiles(writer.PathFor(io::kSpaceMapNodesFile).parent_path(), m.map.ToFiles());
    writer.manifest().metrics = {{"format", io::kSpaceMapFormat}, {"arm", m.arm}};
    writer.Commit();
    if (!m.belief.measured) continue;
    // The belief as `bodyspace calibrate` and `train-body` write it.
    io::ArtifactWriter calibration(dir / m.arm / "calibration", "calibration", false);
    io::WriteFileAtomic(calibration.PathFor("deviation.json"),
                        io::ArmDeviationToJson(m.belief.deviation).dump(2));
    calibration.manifest().metrics = {{"arm", m.arm},
                                      {"residual_after_p99_mm", m.belief.error_bound * 1e3}};
    calibration.Commit();
    if (!m.belief.correction) continue;
    io::ArtifactWriter correction(dir / m.arm / "correction", "body-model", false);
    io::WriteBodyModel(correction.PathFor(io::kBodyModelFileName).string(),
                       m.belief.correction->ToData());
    correction.manifest().metrics = {{"arm", m.arm}, {"test_p99_mm", m.belief.error_bound * 1e3}};
    correction.Commit();
  }
}

// MODELS_DIR/<arm>/reward as `bodyspace learn-reward` writes it, learnt on the map artifact
// whose manifest digest is `space_sha256`.
inline void WriteRewardArtifact(const std::filesystem::path& arm_dir, const Eigen::VectorXd& values,
                                const std::string& space_sha256) {
  io::ArtifactWriter writer(arm_dir / "reward", io::kRewardFieldKind, true);
  io::WriteRewardFieldFiles(writer.PathFor(io::kRewardFieldFile).parent_path(), values);
  writer.manifest().metrics = {{"format", io::kRewardFieldFormat},
                               {"neurons", values.size()},
                               {"space_map_manifest_sha256", space_sha256}};
  writer.Commit();
}

struct ReferenceFixture {
  hw::Cell cell = hw::Cell::Load();
  std::vector<ArmModels> models = CellModels(cell);
  PlanningSpace space{cell, models};
};

inline const ReferenceFixture& Reference() {
  static const ReferenceFixture f;
  return f;
}

}  // namespace bodyspace::plan::testing
