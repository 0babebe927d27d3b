#pragma once

#include <string>
#include <vector>

#include "learn/space_map.h"

namespace bodyspace::learn {

// The shared workspace (Bhat & Mohan 2018, Fig. 3d): the neurons of one arm's map that lie
// where the other arm's map also represents space.
struct SharedWorkspaceOptions {
  // A neuron of the own map is shared when the other map has a neuron within this distance,
  // m. 0 (default): the other map's median edge length, i.e. within one lateral connection of
  // the other map's nearest neuron, which is where that map's coverage ends whatever its
  // resolution.
  double cover_radius = 0.0;

  bool IsValid(std::string* error) const;
};

struct SharedWorkspace {
  std::vector<int> neurons;   // of the own map, ascending
  std::vector<char> mask;     // over the own map's neurons
  double cover_radius = 0.0;  // m, as used

  bool Contains(int neuron) const { return mask[neuron] != 0; }
  int size() const { return static_cast<int>(neurons.size()); }
  bool empty() const { return neurons.empty(); }
};

// `options` must be valid.
SharedWorkspace FindSharedWorkspace(const SpaceMap& own, const SpaceMap& other,
                                    const SharedWorkspaceOptions& options = {});

}  // namespace bodyspace::learn
