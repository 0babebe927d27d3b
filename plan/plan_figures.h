#pragma once

#include "hw/cell.h"
#include "io/plot.h"
#include "io/scene.h"
#include "plan/arm_models.h"
#include "plan/assembly_planner.h"

namespace bodyspace::plan {

// A panel of the paper's Fig. 6 for one decision: top view of the tray with every arm's space
// map coloured by its activity from the parts on the tray (each arm its own hue, brighter =
// more active), the objects, the selected part and target starred, the deciding arm's
// anticipated TCP path (its body model's prediction) and red crosses where an anticipated
// collision made it wait.
io::Figure DecisionTopView(const hw::Cell& cell, const std::vector<ArmModels>& models,
                           const io::Scene& scene, const PlanResult& plan, int decision);

}  // namespace bodyspace::plan
