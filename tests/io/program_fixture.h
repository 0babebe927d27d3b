#pragma once

// The skeleton of the robot-program tests' programs: the reference cell's two arms at the same
// home, no steps yet; each test adds the motions it needs.

#include <string>

#include "io/program.h"

namespace bodyspace::testing {

inline io::Program TwoArmsAtHome(char digest_fill) {
  io::Program p;
  p.cell = "reference-cell";
  p.scene_sha256 = std::string(64, digest_fill);
  for (const char* name : {"rx130b", "tx90l"}) {
    io::ArmProgram a;
    a.name = name;
    a.joint_names = {"j1", "j2", "j3", "j4", "j5", "j6"};
    a.home << 0.1, 0.2, 0.3, 0.0, 1.2, -0.5;
    p.arms.push_back(a);
  }
  return p;
}

}  // namespace bodyspace::testing
