#pragma once

#include <string>

#include "hw/cell.h"
#include "hw/sim.h"
#include "io/plot.h"
#include "io/scene.h"

namespace bodyspace::hw {

// Top view of a simulation (world x right, y up, equal scale): the tray, each arm's base and
// TCP trace, the objects where they started (grey outlines) and where they ended (filled),
// stands with their holes, and a red cross at every violation.
io::Figure SimTopView(const Cell& cell, const io::Scene& scene, const SimulationSummary& summary);
// Gantt chart of the executed steps: one row per arm, a bar per step coloured by its type
// (move, grasp, release, wait), red lines at violations.
io::Figure SimGantt(const SimulationSummary& summary);

}  // namespace bodyspace::hw
