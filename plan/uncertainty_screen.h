#pragma once

#include <map>
#include <string>
#include <vector>

#include "hw/sim.h"
#include "hw/world.h"
#include "io/catalogue.h"
#include "io/scene.h"
#include "plan/assembly_planner.h"
#include "plan/assembly_problem.h"

namespace bodyspace::plan {

// What a detected scene's pose uncertainties (io::PoseUncertainty, the 99 % bounds) allow: a
// part whose bound exceeds the fingers' capture range cannot be grasped for sure, a hole whose
// bound (the stand's position bound plus its yaw bound at the hole's offset) exceeds the
// insertion's play cannot be filled for sure. Neither is planned, and the report says why; a
// program is never emitted on a guess. Objects without the field (true layouts, scenes from
// older perception) are taken as exact here; their margin is the caller's fallback.
struct UncertaintyScreen {
  std::vector<UnplacedPart> refused_parts;  // part id, "pose uncertain: ..."
  std::vector<UnplacedPart> refused_holes;  // hole name, "pose uncertain: ..."

  bool empty() const { return refused_parts.empty() && refused_holes.empty(); }
  // Marks the refusals in `problem` (AssemblyProblem::refused_parts, refused_holes).
  void ApplyTo(AssemblyProblem* problem) const;
};

// m: the least of its tolerance a grasp or an insertion must leave the arm once the object's
// pose bound is taken off (in quadrature, hw::WorldOptions): the planner aims at half of it,
// twice the PMP loop's feedback tolerance (0.05 mm), and the other half is for how the part
// hangs in the fingers. Less is refused.
inline constexpr double kMinReachBudget = 2e-4;

UncertaintyScreen ScreenUncertainty(const io::Catalogue& catalogue, const io::Scene& scene,
                                    const hw::WorldOptions& world);

// The simulator's per-object margins for a detected scene (its objects carry a confidence):
// each object's own bound where it has one (a stand's at its farthest footprint corner), else
// `fallback` (m, the old global detection margin), and the same bounds taken off the grasp's
// and the insertion's tolerances (a part's at its axis, a hole's at its offset from the
// stand's centre). Nothing for a true layout.
void SetDetectionMargins(const io::Catalogue& catalogue, const io::Scene& scene, double fallback,
                         hw::SimOptions* sim);

// The tolerances `world` leaves each part and hole of `scene` (AssemblyProblem's
// grasp_tolerances and insertion_tolerances).
void SetTolerances(const io::Catalogue& catalogue, const io::Scene& scene,
                   const hw::WorldOptions& world, AssemblyProblem* problem);

}  // namespace bodyspace::plan
