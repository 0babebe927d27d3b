#include <mutex>
#include <string>

#include "io/error.h"
#include "io/isa_world.h"
#include "perception/pcl_baseline.h"

namespace bodyspace::perception {

void CheckPclFirewall() {
  io::CheckIsaFirewall();
  static std::once_flag once;
  static std::string problem;
  std::call_once(
      once, [] { problem = io::IsaFirewallProblem(baseline::World(), baseline::kInterfaceBytes); });
  if (!problem.empty()) throw Error(problem);
}

}  // namespace bodyspace::perception
