#pragma once

#include <map>
#include <string>
#include <vector>

#include "hw/cell.h"
#include "hw/world.h"
#include "io/program.h"
#include "io/replay_page.h"
#include "io/scene.h"

namespace bodyspace::hw {

struct ReplayOptions {
  double rate = 20.0;  // frames per second of the page (Hz), lowered to keep within the budget
  // Bytes the frames may take in the page: with three.js (0.65 MB) and the rest the page stays
  // within 3 MB. A long program is sampled at a lower rate (not below 2 Hz) to fit.
  double max_frame_bytes = 2.2e6;
  std::string title;
  std::string source;  // "plan", "sim"
  // As in SimOptions: an arm's moves, grasps and releases stretched by this factor.
  std::map<std::string, double> arm_time_scale;
  WorldOptions world;
  std::vector<std::string> notes;
  std::vector<io::ReplayViolation> violations;  // the simulator's, for a sim report's page
};

// What replay.html shows of `program` run by `arms` (one per arm of `cell`, in its order: the
// simulator's arms as built, or those a planner verified with) on `scene`: every arm's
// collision capsules and held part sampled at options.rate on the executed timeline
// (hw::ExecuteSchedule, as the simulator runs it), the tray, stands, keep-out regions and parts
// at rest, the camera, the grasps, releases and waits, and the closest approach between arms
// per frame. The overall closest approach is searched on every trajectory sample and step
// boundary, the simulator's own time grid, so that it is the simulator's min arm clearance
// for the same arms. Grasps and releases act on a tracked world as in the simulator; a failing
// one leaves the part where it was.
io::ReplayData SampleReplay(const std::vector<Arm>& arms, const Cell& cell, const io::Scene& scene,
                            const io::Program& program, const ReplayOptions& options = {});

}  // namespace bodyspace::hw
