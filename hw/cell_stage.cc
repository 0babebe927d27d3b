#include "hw/cell_stage.h"

#include <cstdio>
#include <filesystem>
#include <sstream>

#include "hw/collision_figures.h"
#include "io/atomic_file.h"
#include "io/cell.h"
#include "io/error.h"

namespace bodyspace::hw {
namespace fs = std::filesystem;

namespace {

// URDF paths relative to the written cell file when they share a tree, so the cell can move
// with its descriptions (the reference cell does).
void RelativeUrdfs(io::CellDescription* d, const fs::path& out) {
  const fs::path dir = fs::absolute(out).parent_path();
  for (io::ArmDescription& a : d->arms) {
    const fs::path rel = fs::path(a.urdf).lexically_relative(dir);
    if (!rel.empty() && rel.native().rfind("..", 0) != 0) a.urdf = rel.string();
  }
}

}  // namespace

bool CellStageOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (perturb && out_path.empty()) return fail("--perturb needs --out CELL");
  if (!perturb && !out_path.empty()) return fail("--out is written only with --perturb");
  if (report_samples < 10 || report_samples > 100000) {
    return fail("report_samples: must be in [10, 100000]");
  }
  std::string sub;
  if (!perturb_options.IsValid(&sub)) return fail(sub);
  return true;
}

CellStageSummary RunCellStage(const CellStageOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw Error("invalid options: " + error);
  const std::string in = options.cell_path.empty() ? io::ReferenceCellPath() : options.cell_path;
  io::CellDescription description = io::ReadCellDescription(in);
  CellStageSummary summary;
  summary.cell = in;
  if (options.perturb) {
    if (fs::exists(options.out_path) && !options.overwrite) {
      throw Error(options.out_path + ": exists; pass --overwrite to replace it");
    }
    // Drawn against the description: an input cell's own deviations are replaced.
    for (io::ArmDescription& a : description.arms) a.deviation.reset();
    const Cell described = Cell::FromDescription(description);
    for (std::size_t i = 0; i < description.arms.size(); ++i) {
      description.arms[i].deviation = DrawDeviation(described.arms()[i], options.perturb_options);
    }
    io::CellDescription out = description;
    RelativeUrdfs(&out, options.out_path);
    io::WriteFileAtomic(options.out_path, io::CellDescriptionToJson(out).dump(2) + "\n");
    summary.written = options.out_path;
  }
  const Cell cell = Cell::FromDescription(description);
  for (std::size_t i = 0; i < cell.arms().size(); ++i) {
    const Arm& described = cell.arms()[i];
    const Arm& built = cell.true_arms()[i];
    const std::vector<Joints> qs =
        TrayWorkspaceConfigurations(described, options.report_samples, 4242);
    CellArmReport r;
    r.arm = described.name();
    r.mesh_fits = described.model.mesh_fits();
    if (!options.figures_dir.empty()) {
      fs::create_directories(options.figures_dir);
      const std::string png = (fs::path(options.figures_dir) / (r.arm + "_collision.png")).string();
      if (DrawMeshCapsuleFits(described.model, png)) r.collision_figure = png;
    }
    const auto& d = description.arms[i].deviation;
    r.profile = d ? d->profile : "none";
    r.tcp = CompareTcp(described, built, qs);
    if (d) {
      io::ArmDeviation rigid = *d;
      rigid.compliance.reset();
      r.rigid = CompareTcp(described, ApplyDeviation(described, rigid), qs);
    } else {
      r.rigid = r.tcp;
    }
    summary.arms.push_back(r);
  }
  return summary;
}

std::string CellStageSummary::BriefReport() const {
  std::ostringstream s;
  s << "cell: ";
  for (std::size_t i = 0; i < arms.size(); ++i) {
    const CellArmReport& a = arms[i];
    s << (i ? "; " : "") << a.arm << " (" << a.profile << ") TCP error over the tray RMS "
      << Millimetres(a.tcp.rms) << " mm, p95 " << Millimetres(a.tcp.p95) << " mm, max "
      << Millimetres(a.tcp.max) << " mm";
  }
  return s.str();
}

std::string CellStageSummary::FullReport() const {
  std::ostringstream s;
  s << "cell " << cell << "\n";
  for (const CellArmReport& a : arms) {
    s << "  " << a.arm << " (" << a.profile << "), " << a.tcp.samples
      << " top-down configurations over the tray, 10-150 mm high:\n"
      << "    as built vs described: RMS " << Millimetres(a.tcp.rms) << " mm, p95 "
      << Millimetres(a.tcp.p95) << " mm, p99 " << Millimetres(a.tcp.p99) << " mm, max "
      << Millimetres(a.tcp.max) << " mm\n"
      << "    without joint compliance: RMS " << Millimetres(a.rigid.rms) << " mm, max "
      << Millimetres(a.rigid.max) << " mm\n";
    if (!a.mesh_fits.empty()) {
      s << "    collision meshes fitted to capsules (volume over the mesh's):\n";
      for (const MeshCapsuleFit& f : a.mesh_fits) {
        char line[256];
        std::snprintf(
            line, sizeof(line), "      %-16s %-18s %5d vertices  r %5.1f mm  length %6.1f mm  %s\n",
            f.link.c_str(), f.name.c_str(), f.vertices, f.radius * 1e3, f.length * 1e3,
            f.mesh_volume > 0
                ? (std::to_string(f.capsule_volume / f.mesh_volume).substr(0, 4) + "x").c_str()
                : "open mesh");
        s << line;
      }
    }
    if (!a.collision_figure.empty()) s << "    drawn: " << a.collision_figure << "\n";
  }
  if (!written.empty()) s << "wrote " << written << "\n";
  return s.str();
}

}  // namespace bodyspace::hw
