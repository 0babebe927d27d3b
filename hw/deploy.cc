#include "hw/deploy.h"

#include <unistd.h>

#include <sstream>

#include "hw/cell.h"
#include "hw/val3_export.h"
#include "io/atomic_file.h"
#include "io/error.h"
#include "io/manifest.h"
#include "io/program.h"
#include "io/staging.h"
#include "io/val3_writer.h"

namespace bodyspace::hw {
namespace fs = std::filesystem;
using io::ArmProgram;
using io::Manifest;
using io::Program;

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
  if (gripper_output && !io::IsCs8OutputLink(*gripper_output)) {
    return fail("gripper_output: \"" + *gripper_output + "\" is no CS8 output (<board>\\%Q<n>)");
  }
  if (part_present_input && !io::IsCs8InputLink(*part_present_input)) {
    return fail("part_present_input: \"" + *part_present_input +
                "\" is no CS8 input (<board>\\%I<n>)");
  }
  return true;
}

std::string DeploySummary::BriefReport() const {
  std::ostringstream s;
  s << "deploy " << arm << ": VAL3 application " << application << " (" << files.size()
    << " files, motion at " << speed_percent << " %) in " << folder.string();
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
    << "  3. Check in " << application << ".dtx the I/O links against the wiring: gripper valve "
    << io.gripper_output << ",\n     part present " << io.part_present_input << ", step counter "
    << io::BlockLink(io.step_outputs, 0, true) << "..";
  for (const auto& [peer, block] : io.peer_inputs) {
    s << ", " << peer << "'s counter " << io::BlockLink(block, 0, false) << "..";
  }
  s << ";\n     the tool tGripper and mBlend / mStop / mLine (" << speed_percent << " %); "
    << linear_moves << " movel points (pS*) to touch up;\n"
    << "     run at a low monitor speed first.\n";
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
  const Manifest manifest = io::ReadAndVerifyArtifact(plan, "plan");
  const Program program = io::ReadProgram((plan / "program.json").string());
  if (program.Find(options.arm) == nullptr) {
    std::string arms;
    for (const ArmProgram& a : program.arms) arms += (arms.empty() ? "" : ", ") + a.name;
    throw Error((plan / "program.json").string() + ": no program for arm \"" + options.arm +
                "\" (the plan has: " + arms + ")");
  }

  Val3ExportOptions export_options;
  if (options.speed_percent) {
    export_options.speed_percent = *options.speed_percent;
  } else if (manifest.producer.options.contains("speed_override") &&
             manifest.producer.options["speed_override"].is_number()) {
    export_options.speed_percent =
        100.0 * manifest.producer.options["speed_override"].get<double>();
  }
  std::string cell_path = options.cell_path;
  for (const io::ManifestInput& in : manifest.inputs) {
    if (cell_path.empty() && in.role == "cell") cell_path = in.path;
  }
  if (cell_path.empty()) cell_path = io::ReferenceCellPath();
  const Cell cell = Cell::Load(cell_path);
  if (cell.description().name != program.cell) {
    throw Error(cell_path + ": cell \"" + cell.description().name + "\", but the plan is for \"" +
                program.cell + "\" (pass --cell)");
  }
  std::vector<std::string> arms;
  for (const ArmProgram& a : program.arms) arms.push_back(a.name);
  const io::ArmDescription& description = cell.description().Arm(options.arm);
  if (!description.HasVal3Controller()) {
    throw Error(cell.description().source + ": arm \"" + options.arm + "\" has controller \"" +
                description.controller +
                "\"; deploy writes VAL3 for Stäubli CS8 controllers only (its ROS trajectory is in "
                "the plan's ros/)");
  }
  io::ControllerIo wiring = description.controller_io ? *description.controller_io
                                                      : io::DefaultControllerIo(arms, options.arm);
  if (options.gripper_output) wiring.gripper_output = *options.gripper_output;
  if (options.part_present_input) wiring.part_present_input = *options.part_present_input;
  if (options.step_outputs) wiring.step_outputs = *options.step_outputs;
  for (const auto& [peer, block] : options.peer_inputs) wiring.peer_inputs[peer] = block;
  if (!io::CheckControllerIo(wiring, arms, options.arm, 16, &error)) {
    throw Error("invalid wiring: " + error);
  }
  export_options.io_overrides[options.arm] = wiring;
  const io::Val3Options val3 = Val3OptionsFor(cell, program, export_options);
  const std::map<std::string, std::string> files = io::Val3Application(program, options.arm, val3);

  DeploySummary summary;
  summary.arm = options.arm;
  summary.application = io::Val3ApplicationName(options.arm);
  summary.speed_percent = val3.speed_percent;
  summary.io = wiring;
  summary.linear_moves = static_cast<int>(val3.arms.at(options.arm).linear_moves.size());
  for (const ArmProgram& a : program.arms) {
    if (a.name != options.arm) summary.other_arms.push_back(a.name);
  }
  const fs::path to(options.to_dir);
  summary.folder = to / summary.application;
  // Before the existence check, as io::ArtifactWriter does: it may put back the folder a killed
  // replacement had moved aside.
  io::RemoveStaleStaging(summary.folder);
  if (fs::exists(summary.folder, ec) && !options.overwrite) {
    throw Error(summary.folder.string() + ": exists; pass --overwrite to replace it");
  }
  fs::create_directories(to, ec);
  if (ec) throw Error(to.string() + ": cannot create directory: " + ec.message());

  // Staged beside its final place so that the rename is atomic (same file system).
  const fs::path staging = io::TemporarySibling(summary.folder);
  try {
    fs::create_directories(staging);
    for (const auto& [name, content] : files) {
      io::WriteFileAtomic(staging / name, content);
      summary.files.push_back(name);
    }
    if (fs::exists(summary.folder)) {
      io::ReplaceAtomically(staging, summary.folder);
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

}  // namespace bodyspace::hw
