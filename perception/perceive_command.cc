#include <iostream>

#include "io/stage.h"
#include "perception/perceive_stage.h"

int main(int argc, char** argv) {
  using namespace bodyspace;
  perception::PerceiveStageOptions o;
  bool verbose = false;
  return io::StageMain(
      argc, argv, "perceive",
      "detect fuses, stands and filled holes in an RGB-D frame or cloud -> detected scene",
      [&](CLI::App& app) -> std::function<int()> {
        app.add_option("--cell", o.cell_path, "cell file (default: the built-in reference cell)");
        app.add_option("--frame", o.frame_dir, "frame directory (bodyspace render, or recorded)")
            ->transform(io::ArtifactInput());
        app.add_option("--cloud", o.cloud_path,
                       "instead of --frame: a PCD of world-frame points from any sensor")
            ->transform(io::ArtifactInput());
        app.add_option("--out", o.out_path, "detected scene to write (bodyspace.scene/1)")
            ->required();
        app.add_option("--debug", o.debug_png, "PNG overlay of the detections on the colour image");
        app.add_flag("--overwrite", o.overwrite, "replace an existing scene file");
        app.add_flag("-v,--verbose", verbose, "print the full report");
        return [&]() {
          const auto summary = perception::RunPerceiveStage(o);
          std::cout << (verbose ? summary.FullReport() : summary.BriefReport()) << "\nwrote "
                    << o.out_path << "\n";
          return 0;
        };
      });
}
