#pragma once

// A layout of `bodyspace scene` for the planner tests, generated in place; a kind that cannot be
// laid out fails the test that asked for it.

#include <gtest/gtest.h>

#include "datasets/scene_generator.h"
#include "hw/cell.h"
#include "io/scene.h"

namespace bodyspace::plan::testing {

inline io::Scene Layout(const hw::Cell& cell, datasets::LayoutKind kind, unsigned seed) {
  datasets::SceneOptions o;
  o.kind = kind;
  o.seed = seed;
  io::Scene scene;
  const auto s = datasets::GenerateScene(cell, o, &scene);
  EXPECT_TRUE(s.success) << s.message;
  return scene;
}

}  // namespace bodyspace::plan::testing
