#pragma once

#include <map>
#include <string>

#include "hw/cell.h"
#include "io/controller_io.h"
#include "io/program.h"
#include "io/val3_writer.h"

namespace bodyspace::hw {

// What the VAL3 writer (io/val3_writer.h) takes from the cell, for every arm of `program`:
//  - the tool: flange -> TCP of the arm's URDF as described (what the controller is told; the
//    as-built tool error stays the learnt models' business);
//  - the wiring: the cell file's controller_io, else io::DefaultControllerIo, with
//    `io_overrides` (arm -> wiring, e.g. from `bodyspace deploy` flags) on top;
//  - the straight moves: a move whose TCP, on the described kinematics, runs along a straight
//    line (within line_tolerance) with a constant orientation (within angle_tolerance) is
//    written as one movel to its end pose (pointRx, robot base frame = VAL3 world). On a
//    controller whose kinematics match the description this is the plan's path; the pointRx is
//    what an integrator touches up at the pendant.
struct Val3ExportOptions {
  double speed_percent = 30.0;
  double line_tolerance = 0.0005;         // m
  double angle_tolerance = M_PI / 360.0;  // rad
  double min_line_length = 0.005;         // m: shorter moves stay joint moves
  std::map<std::string, io::ControllerIo> io_overrides;
  bool IsValid(std::string* error) const;
};

// Throws Error for an arm the cell lacks or options that fail IsValid.
io::Val3Options Val3OptionsFor(const Cell& cell, const io::Program& program,
                               const Val3ExportOptions& options = {});

}  // namespace bodyspace::hw
