// The `bodyspace` front: `bodyspace <stage> args...` runs `bodyspace-<stage> args...` from the
// directory this executable lives in (git style), so every stage stays a small program of its
// own that tests and scripts can also call directly. `bodyspace --help` lists the stages with
// the one-line summary each prints for --describe, so the list cannot drift from the stages.
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "io/manifest.h"
#include "io/stage.h"

namespace fs = std::filesystem;

namespace {

constexpr const char* kPrefix = "bodyspace-";
// Benchmarks are built next to the stages but are not stages.
constexpr const char* kBenchPrefix = "bodyspace-bench-";

std::vector<std::string> Stages(const fs::path& dir) {
  std::vector<std::string> stages;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(kPrefix, 0) != 0 || name.rfind(kBenchPrefix, 0) == 0) continue;
    if (!e.is_regular_file() || ::access(e.path().c_str(), X_OK) != 0) continue;
    stages.push_back(name.substr(std::strlen(kPrefix)));
  }
  std::sort(stages.begin(), stages.end());
  return stages;
}

std::string Describe(const fs::path& exe) {
  const std::string cmd = "'" + exe.string() + "' --describe 2>/dev/null";
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return "";
  std::array<char, 512> buf{};
  std::string out;
  if (std::fgets(buf.data(), buf.size(), p) != nullptr) out = buf.data();
  ::pclose(p);
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out;
}

int Usage(const fs::path& dir, std::ostream& os) {
  os << "bodyspace: internal models of body and space for robot arms sharing a workspace\n\n"
        "usage: bodyspace <stage> [options]   (bodyspace <stage> --help for a stage's options)\n\n"
        "stages:\n";
  for (const auto& s : Stages(dir)) {
    std::string line = "  " + s;
    line.resize(std::max<std::size_t>(line.size() + 2, 18), ' ');
    os << line << Describe(dir / (kPrefix + s)) << "\n";
  }
  return 0;
}

// OpenBLAS 0.3.21 (Debian 12) does not know AMD's Zen 4 and Zen 5 and runs its AVX2 (Haswell)
// kernels there although they execute AVX-512; on the Zen 5 build machine the body model's J^T J
// costs 35 % less CPU time with its SkylakeX kernels. It chooses once, in its library constructor,
// from OPENBLAS_CORETYPE, before any code of a stage runs: so the front names the AVX-512 kernels
// for the stage it starts when the CPU has everything they use and the user chose none
// (learn::DenseKernelsName() reports the kernels in use). Results then depend on the kernels, as
// they do on the machine.
void PreferAvx512BlasKernels() {
#if defined(__x86_64__)
  if (std::getenv("OPENBLAS_CORETYPE") != nullptr) return;
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512cd") &&
      __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq") &&
      __builtin_cpu_supports("avx512vl")) {
    ::setenv("OPENBLAS_CORETYPE", "SkylakeX", 0);
  }
#endif
}

}  // namespace

int main(int argc, char** argv) {
  const fs::path dir = bodyspace::io::ExecutableDirectory();
  if (argc < 2) {
    Usage(dir, std::cerr);
    return 2;
  }
  const std::string stage = argv[1];
  if (stage == "-h" || stage == "--help" || stage == "help") return Usage(dir, std::cout);
  if (stage == "--version") {
    std::cout << "bodyspace " << BODYSPACE_PROJECT_VERSION << "-" << bodyspace::io::CodeVersion()
              << "\n";
    return 0;
  }
  const fs::path exe = dir / (kPrefix + stage);
  if (stage.find('/') != std::string::npos || ::access(exe.c_str(), X_OK) != 0) {
    std::cerr << "bodyspace: error: unknown stage \"" << stage
              << "\" (bodyspace --help lists the stages)\n";
    return 2;
  }
  std::vector<char*> args;
  std::string exe_str = exe.string();
  args.push_back(exe_str.data());
  for (int i = 2; i < argc; ++i) args.push_back(argv[i]);
  args.push_back(nullptr);
  PreferAvx512BlasKernels();
  ::execv(exe_str.c_str(), args.data());
  std::cerr << "bodyspace: error: cannot run " << exe_str << ": " << std::strerror(errno) << "\n";
  return 1;
}
