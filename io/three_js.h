#pragma once

#include <string>
#include <string_view>

namespace bodyspace::io {

// three.js as the build brought it from the npm registry (io/three_js.cmake, pinned version):
// the UMD build's source, inlined into replay pages so that they open without a network.
// Empty version and source when the build could not fetch it; then the reason says why.
std::string_view ThreeJsVersion();
std::string ThreeJsSource();
std::string_view ThreeJsUnavailableReason();

}  // namespace bodyspace::io
