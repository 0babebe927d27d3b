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
#include "io/body_model_format.h"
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
  if (std::filesystem::exists(body_file) && std::filesystem::exists(map_dir / "edges.mtx")) {
    try {
      return MakeArmModels(arm, learn::BodyModel::Load(body_file),
                           learn::SpaceMap::FromFiles(io::ReadSpaceMapFiles(map_dir)));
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
  std::filesystem::create_directories(map_dir);
  io::WriteBodyModel(body_file.string(), body.ToData());
  io::WriteSpaceMapFiles(map_dir, map.ToFiles());
  return MakeArmModels(arm, std::move(body), std::move(map));
}

inline std::vector<ArmModels> CellModels(const hw::Cell& cell, const std::string& recipe = "v2") {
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
