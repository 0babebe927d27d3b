// bodyspace regress: the pinned pipeline against a baseline file.
#include <iostream>

#include "io/error.h"
#include "io/regress.h"
#include "io/stage.h"

int main(int argc, char** argv) {
  using namespace bodyspace;
  return io::StageMain(
      argc, argv, "regress",
      "run the pinned pipeline on pinned seeds and compare its metrics with a baseline",
      [](CLI::App& app) -> std::function<int()> {
        // Flags bind to storage that outlives this set-up function (the run lambda reads it).
        struct Flags {
          io::RegressOptions options;
          std::string baseline;
          std::string work = "regress_out";
        };
        auto flags = std::make_shared<Flags>();
        io::RegressOptions* o = &flags->options;
        app.add_option("--baseline", flags->baseline,
                       "baseline file (bodyspace.regress-baseline/1)")
            ->required();
        app.add_option("--profile", o->profile,
                       "quick (CI, a few minutes on 2 cores) or full (make regress)")
            ->capture_default_str();
        app.add_option("--work", flags->work,
                       "directory the pipeline writes into (an earlier run's is replaced)")
            ->capture_default_str();
        app.add_flag("--update", o->update, "rewrite the baseline from this run");
        app.add_flag("--strict-digests", o->strict_digests,
                     "fail on a changed program digest too (same machine type only)");
        return [flags, o]() {
          o->baseline = flags->baseline;
          o->work_dir = flags->work;
          o->bin_dir = io::ExecutableDirectory();  // the stages live beside this one
          const io::RegressSummary s = io::RunRegress(*o);
          std::cout << s.FullReport();
          return s.Ok() || s.updated ? 0 : 1;  // an update reports what moved
        };
      });
}
