#pragma once

#include <sstream>
#include <string>

namespace bodyspace::io {

// A value as the readers' and models' messages quote it: six significant digits, enough to
// tell a limit from a value just past it without printing the double's noise.
inline std::string NumberText(double v) {
  std::ostringstream out;
  out.precision(6);
  out << v;
  return out.str();
}

}  // namespace bodyspace::io
