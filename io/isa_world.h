#pragma once

// The two instruction-set worlds of one program (CMakeLists.txt and notebooks_docs/
// architecture.md, "The ISA firewall"): our code at the machine's width, and the *_baseline.cc
// libraries that include PCL at baseline x86-64 like Debian's PCL itself. This header is read by
// both, so it holds only PODs, declarations and macros: an inline function here would be
// compiled twice with different instructions under one mangled name.

#include <cstddef>
#include <string>

// Exports a baseline library's interface; everything else in it stays hidden, so its Eigen
// instantiations never meet ours.
#define BODYSPACE_BASELINE_API __attribute__((visibility("default")))

// The vector width the including translation unit is compiled for.
#if defined(__AVX512F__)
#define BODYSPACE_VECTOR_BITS 512
#elif defined(__AVX__)
#define BODYSPACE_VECTOR_BITS 256
#else
#define BODYSPACE_VECTOR_BITS 128
#endif

// What a translation unit that includes <Eigen/Core> assumes of Eigen's heap; `interface_bytes`
// is the summed size of the PODs its world passes across (so both sides must agree on it).
#define BODYSPACE_THIS_ISA_WORLD(label, interface_bytes_)                              \
  ::bodyspace::io::IsaWorld {                                                          \
    label, EIGEN_MAX_ALIGN_BYTES, EIGEN_MALLOC_ALREADY_ALIGNED, BODYSPACE_VECTOR_BITS, \
        static_cast<std::size_t>(interface_bytes_)                                     \
  }

namespace bodyspace::io {

struct IsaWorld {
  const char* label;                 // "native", "io baseline", ...
  int eigen_max_align_bytes;         // EIGEN_MAX_ALIGN_BYTES
  int eigen_malloc_already_aligned;  // 1: Eigen's heap is plain malloc/free
  int vector_bits;                   // 128 (SSE), 256 (AVX), 512 (AVX-512)
  std::size_t interface_bytes;
};

// The world of our own code (io/isa_world.cc, compiled like learn/ and plan/).
IsaWorld NativeWorld();

// Empty when `baseline` may share the heap with Debian's PCL and talk to `native` through
// `expected_interface_bytes` of PODs, and when our Eigen's heap blocks have the alignment our
// code was compiled to assume (a linker that merged a baseline copy of Eigen's allocator into
// our code would hand out 16-byte aligned blocks); otherwise one line saying what broke.
std::string IsaFirewallProblem(const IsaWorld& baseline, std::size_t expected_interface_bytes);

// Checks io's baseline library (the PCD reader) once per process and throws Error with that
// line when it fails. io::StageMain calls it before a stage runs; perception/ checks its own
// library the same way before its first PCL call.
void CheckIsaFirewall();

}  // namespace bodyspace::io
