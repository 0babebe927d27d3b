#include "io/deploy.h"

#include <unistd.h>

#include <sstream>

#include "io/atomic_file.h"
#include "io/error.h"
#include "io/manifest.h"
#include "io/program.h"
#include "io/val3_writer.h"

namespace bodyspace::io {
namespace fs = std::filesystem;

bool DeployOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (plan_dir.empty()) return fail("plan: name the plan artifact directory");
  if (arm.empty()) return fail("arm: name the arm to deploy");
  if (to_dir.empty()) return fail("to: name the directory that plays usr/usrapp/");
  if (speed_percent && !(*speed_percent > 0.0 && *speed_percent <= 100.0)) {
    return fail("speed_percent: must be in (0, 100]");
  }
  return true;
}

std::string DeploySummary::BriefReport() const {
  std::ostringstream s;
  s << "deploy " << arm << ": VAL3 application " << application << " (" << files.size()
    << " files, mNom at " << speed_percent << " %) in " << folder.string();
  return s.str();
}

std::string DeploySummary::TransferSteps() const {
  std::ostringstream s;
  s << "Transfer to the " << arm << " controller (CS8, VAL3 s7):\n"
    << "  1. Copy the folder " << folder.string() << " into the controller's /usr/usrapp/:\n"
    << "     by FTP in binary mode (cd /usr/usrapp, mkdir " << application << ", cd " << application
    << ", put each of its " << files.size() << " files),\n"
    << "     with the SRS transfer manager, or from a USB stick at the pendant.\n"
    << "  2. At the pendant: Application manager > VAL3 applications > +Disk > " << application
    << " (load).\n"
    << "  3. Check in " << application << ".dtx the I/O links (gripper, step counter, peer\n"
    << "     inputs) against the cell's wiring, the tool tGripper and mNom (" << speed_percent
    << " %);\n     run at a low monitor speed first.\n";
  if (!other_arms.empty()) {
    s << "  4. The plan also drives ";
    for (std::size_t i = 0; i < other_arms.size(); ++i) s << (i ? ", " : "") << other_arms[i];
    s << ", synchronised through the step counters:\n     deploy and start "
      << (other_arms.size() == 1 ? "its application" : "their applications")
      << " too (bodyspace deploy --arm <arm>).\n";
  }
  return s.str();
}

DeploySummary RunDeploy(const DeployOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw Error("invalid options: " + error);
  const fs::path plan(options.plan_dir);
  std::error_code ec;
  if (!fs::is_directory(plan, ec)) {
    throw Error(options.plan_dir + ": no such plan directory (bodyspace plan --out writes one)");
  }
  if (!fs::exists(plan / "program.json", ec)) {
    throw Error((plan / "program.json").string() +
                ": missing: not a plan artifact, or a plan that did not verify");
  }
  // The hashes in the manifest guard against a program edited or cut short since planning.
  const Manifest manifest = ReadAndVerifyArtifact(plan, "plan");
  const Program program = ReadProgram((plan / "program.json").string());
  if (program.Find(options.arm) == nullptr) {
    std::string arms;
    for (const ArmProgram& a : program.arms) arms += (arms.empty() ? "" : ", ") + a.name;
    throw Error((plan / "program.json").string() + ": no program for arm \"" + options.arm +
                "\" (the plan has: " + arms + ")");
  }

  Val3Options val3;
  if (options.speed_percent) {
    val3.speed_percent = *options.speed_percent;
  } else if (manifest.producer.options.contains("speed_override") &&
             manifest.producer.options["speed_override"].is_number()) {
    val3.speed_percent = 100.0 * manifest.producer.options["speed_override"].get<double>();
  }
  const std::map<std::string, std::string> files = Val3Application(program, options.arm, val3);

  DeploySummary summary;
  summary.arm = options.arm;
  summary.application = Val3ApplicationName(options.arm);
  summary.speed_percent = val3.speed_percent;
  for (const ArmProgram& a : program.arms) {
    if (a.name != options.arm) summary.other_arms.push_back(a.name);
  }
  const fs::path to(options.to_dir);
  summary.folder = to / summary.application;
  if (fs::exists(summary.folder, ec) && !options.overwrite) {
    throw Error(summary.folder.string() + ": exists; pass --overwrite to replace it");
  }
  fs::create_directories(to, ec);
  if (ec) throw Error(to.string() + ": cannot create directory: " + ec.message());

  // Staged beside its final place so that the rename is atomic (same file system).
  const fs::path staging = TemporarySibling(summary.folder);
  try {
    fs::create_directories(staging);
    for (const auto& [name, content] : files) {
      WriteFileAtomic(staging / name, content);
      summary.files.push_back(name);
    }
    if (fs::exists(summary.folder)) {
      const fs::path old = TemporarySibling(summary.folder);
      fs::rename(summary.folder, old);
      fs::rename(staging, summary.folder);
      fs::remove_all(old);
    } else {
      fs::rename(staging, summary.folder);
    }
  } catch (const fs::filesystem_error& e) {
    fs::remove_all(staging, ec);
    throw Error(summary.folder.string() + ": cannot write the application: " + e.what());
  } catch (...) {
    fs::remove_all(staging, ec);
    throw;
  }
  return summary;
}

}  // namespace bodyspace::io
