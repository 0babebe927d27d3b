// bodyspace regress: the pinned pipeline against a baseline file (issue 9).
#include <iostream>

#include "io/error.h"
#include "io/regress.h"
#include "io/stage.h"

namespace {
// Stage executables live beside this one (as the front finds them).
std::filesystem::path OwnDirectory() {
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path(".") : self.parent_path();
}
}  // namespace

int main(int argc, char** argv) {
  using namespace bodyspace;
  return io::StageMain(
      argc, argv, "regress",
      "run the pinned pipeline on pinned seeds and compare its metrics with a baseline",
      [](CLI::App& app) -> std::function<int()> {
        auto o = std::make_shared<io::RegressOptions>();
        std::string baseline, work = "regress_out";
        app.add_option("--baseline", baseline, "baseline file (bodyspace.regress-baseline/1)")
            ->required();
        app.add_option("--profile", o->profile, "quick (CI, about a minute) or full")
            ->capture_default_str();
        app.add_option("--work", work, "directory the pipeline writes into (replaced)")
            ->capture_default_str();
        app.add_flag("--update", o->update, "rewrite the baseline from this run");
        app.add_flag("--strict-digests", o->strict_digests,
                     "fail on a changed program digest too (same machine type only)");
        return [=]() {
          o->baseline = baseline;
          o->work_dir = work;
          o->bin_dir = OwnDirectory();
          const io::RegressSummary s = io::RunRegress(*o);
          std::cout << s.FullReport();
          return s.Ok() ? 0 : 1;
        };
      });
}
