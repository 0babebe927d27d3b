#pragma once

#include <stdexcept>
#include <string>

namespace bodyspace {

// The one exception type for bad data and failed operations. Its text says what failed and
// where (file, line, field) so a command can print it as its single line of failure.
// Programming errors use assert, not this.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

// Throws Error("<where>: <what>") when `ok` is false.
inline void Require(bool ok, const std::string& where, const std::string& what) {
  if (!ok) throw Error(where + ": " + what);
}

}  // namespace bodyspace
