#pragma once

#include "io/catalogue.h"
#include "io/point_cloud.h"

namespace bodyspace::perception {

// Points on the surface of a catalogue object in its own frame (origin at the centre of its
// base, z up, x along a box's length), about `spacing` apart: a cylinder's top and wall; a box's
// top, sides and, for stands, every hole's wall and floor, with the top face open over the holes.
// The base, which the camera never sees, is left out. This is the target ICP aligns the observed
// points to; it is sampled from the catalogue's numbers directly, independently of the
// renderer's meshes.
io::Points3 SampleModelSurface(const io::ObjectKind& kind, double spacing);

}  // namespace bodyspace::perception
