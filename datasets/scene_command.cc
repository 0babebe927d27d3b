#include <filesystem>
#include <iostream>
#include <map>

#include "datasets/scene_generator.h"
#include "io/error.h"
#include "io/stage.h"

int main(int argc, char** argv) {
  using namespace bodyspace;
  std::string cell_path, kind = "scattered", out, fuse_arm, stand_arm;
  std::vector<std::string> counts;
  unsigned seed = 1;
  bool overwrite = false, allow_unreachable = false;
  datasets::SceneOptions o;
  return io::StageMain(
      argc, argv, "scene", "generate a ground-truth layout of fuses and stands on the tray",
      [&](CLI::App& app) -> std::function<int()> {
        app.add_option("--cell", cell_path, "cell file (default: the built-in reference cell)");
        app.add_option("--kind", kind,
                       "structured | scattered | redundant | cooperation | two-types | random")
            ->capture_default_str();
        app.add_option("--seed", seed, "random seed")->capture_default_str();
        app.add_option("--count", counts, "random layouts: KIND=N, repeatable (fuse-14x51=4)");
        app.add_flag("--allow-unreachable", allow_unreachable,
                     "random layouts: also place objects no arm reaches");
        app.add_option("--fuse-arm", fuse_arm, "cooperation: the arm that alone reaches the fuses");
        app.add_option("--stand-arm", stand_arm, "cooperation: the arm that alone reaches the stand");
        app.add_option("--min-gap", o.min_gap, "free space between objects (m)")->capture_default_str();
        app.add_option("--out", out, "scene file to write (bodyspace.scene/1)")->required();
        app.add_flag("--overwrite", overwrite, "replace an existing file");
        return [&]() {
          o.kind = datasets::LayoutKindFromString(kind);
          o.seed = seed;
          o.fuse_arm = fuse_arm;
          o.stand_arm = stand_arm;
          o.require_reachable = !allow_unreachable;
          for (const auto& c : counts) {
            const auto eq = c.find('=');
            if (eq == std::string::npos) throw Error("--count " + c + ": expected KIND=N");
            try {
              o.counts[c.substr(0, eq)] = std::stoi(c.substr(eq + 1));
            } catch (const std::exception&) {
              throw Error("--count " + c + ": N is not an integer");
            }
          }
          if (std::filesystem::exists(out) && !overwrite) {
            throw Error(out + ": already exists (pass --overwrite to replace it)");
          }
          const hw::Cell cell = hw::Cell::Load(cell_path.empty() ? io::ReferenceCellPath() : cell_path);
          io::Scene scene;
          const auto summary = datasets::GenerateScene(cell, o, &scene);
          if (!summary.success) throw Error(summary.message);
          io::WriteScene(out, scene);
          std::cout << summary.BriefReport() << "\nwrote " << out << "\n";
          return 0;
        };
      });
}
