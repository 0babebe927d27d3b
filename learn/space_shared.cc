#include "learn/space_shared.h"

#include <cassert>
#include <cmath>
#include <sstream>

#include "learn/space_metrics.h"

namespace bodyspace::learn {

bool SharedWorkspaceOptions::IsValid(std::string* error) const {
  if (cover_radius >= 0.0 && std::isfinite(cover_radius)) return true;
  if (error != nullptr) {
    std::ostringstream s;
    s << "cover_radius = " << cover_radius << ": must be >= 0 m (0: automatic)";
    *error = s.str();
  }
  return false;
}

SharedWorkspace FindSharedWorkspace(const SpaceMap& own, const SpaceMap& other,
                                    const SharedWorkspaceOptions& options) {
  assert(options.IsValid(nullptr));
  SharedWorkspace shared;
  shared.mask.assign(static_cast<size_t>(own.num_neurons()), 0);
  double radius = options.cover_radius;
  if (radius <= 0.0) {
    std::vector<double> lengths = other.EdgeLengths();
    radius = Quantile(&lengths, 0.5);
  }
  shared.cover_radius = radius;
  if (other.empty() || radius <= 0.0) return shared;
  for (int i = 0; i < own.num_neurons(); ++i) {
    double d;
    other.Nearest(own.weight(i), &d);
    if (d <= radius) {
      shared.mask[i] = 1;
      shared.neurons.push_back(i);
    }
  }
  return shared;
}

}  // namespace bodyspace::learn
