#include "io/isa_world.h"

#include <Eigen/Core>
#include <cstdint>
#include <mutex>

#include "io/error.h"
#include "io/pcd_baseline.h"

namespace bodyspace::io {

IsaWorld NativeWorld() { return BODYSPACE_THIS_ISA_WORLD("native", baseline::kInterfaceBytes); }

namespace {

std::string Describe(const IsaWorld& w) {
  return std::string(w.label) + " (" + std::to_string(w.vector_bits) + "-bit vectors, Eigen " +
         std::to_string(w.eigen_max_align_bytes) + "-byte aligned, " +
         (w.eigen_malloc_already_aligned ? "plain malloc" : "Eigen's aligned malloc") + ")";
}

// Our Eigen's heap blocks, of a few sizes: each must have the alignment our code's aligned packet
// loads assume. One that does not means the program runs another world's allocator.
bool NativeHeapIsAligned() {
  const std::uintptr_t align = EIGEN_MAX_ALIGN_BYTES > 0 ? EIGEN_MAX_ALIGN_BYTES : 1;
  for (Eigen::Index n = 1; n <= 40; n += 3) {
    Eigen::VectorXd v(n);
    Eigen::MatrixXf m(n, 3);
    if (reinterpret_cast<std::uintptr_t>(v.data()) % align != 0) return false;
    if (reinterpret_cast<std::uintptr_t>(m.data()) % align != 0) return false;
  }
  return true;
}

}  // namespace

std::string IsaFirewallProblem(const IsaWorld& baseline, std::size_t expected_interface_bytes) {
  const IsaWorld native = NativeWorld();
  if (baseline.eigen_max_align_bytes > 16 || !baseline.eigen_malloc_already_aligned) {
    return std::string("ISA firewall: ") + Describe(baseline) +
           " does not allocate like Debian's PCL (16-byte aligned, plain malloc): its "
           "*_baseline.cc files must build with BODYSPACE_BASELINE_FLAGS";
  }
  if (baseline.interface_bytes != expected_interface_bytes) {
    return std::string("ISA firewall: ") + Describe(baseline) + " passes " +
           std::to_string(baseline.interface_bytes) + " bytes of interface PODs, " +
           Describe(native) + " expects " + std::to_string(expected_interface_bytes) +
           ": the two sides were built from different headers or layouts";
  }
  if (!NativeHeapIsAligned()) {
    return std::string("ISA firewall: ") + Describe(native) +
           " received a heap block below its alignment: a baseline copy of Eigen's allocator "
           "was linked into native code (a *_baseline.cc object in a static library?)";
  }
  return "";
}

void CheckIsaFirewall() {
  static std::once_flag once;
  static std::string problem;
  std::call_once(
      once, [] { problem = IsaFirewallProblem(baseline::World(), baseline::kInterfaceBytes); });
  if (!problem.empty()) throw Error(problem);
}

}  // namespace bodyspace::io
