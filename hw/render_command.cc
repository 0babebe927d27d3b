#include <iostream>

#include "hw/render_stage.h"
#include "io/stage.h"

int main(int argc, char** argv) {
  using namespace bodyspace;
  hw::RenderStageOptions o;
  std::string noise = "kinect";
  return io::StageMain(
      argc, argv, "render",
      "simulated Kinect RGB-D frame of a scene (Embree ray casting) -> frame artifact",
      [&](CLI::App& app) -> std::function<int()> {
        app.add_option("--cell", o.cell_path, "cell file (default: the built-in reference cell)");
        app.add_option("--scene", o.scene_path, "scene to render (bodyspace.scene/1)")
            ->required()
            ->transform(io::ArtifactInput());
        app.add_option("--out", o.out_dir, "frame directory to write")->required();
        app.add_option("--seed", o.render.seed, "seed of the sensor noise")->capture_default_str();
        app.add_option("--frames", o.frames,
                       "depth frames of the view, each with its own noise (fused by perceive)")
            ->capture_default_str();
        app.add_option("--noise", noise, "depth noise: kinect | none (exact depth)")
            ->capture_default_str();
        app.add_option("--segments", o.meshes.segments, "sides of cylinders and holes")
            ->capture_default_str();
        app.add_flag("--with-arms", o.with_arms, "draw the arms at their home configurations");
        app.add_flag("--overwrite", o.overwrite, "replace an existing frame");
        return [&]() {
          o.render.noise = hw::DepthNoiseFromString(noise);
          const auto summary = hw::RunRenderStage(o);
          std::cout << summary.BriefReport() << "\nwrote " << o.out_dir << "\n";
          return 0;
        };
      });
}
