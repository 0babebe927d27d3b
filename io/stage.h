#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <functional>
#include <string>

namespace bodyspace::io {

// The common shape of every `bodyspace-<stage>` executable (COLMAP's RunX): `setup` declares
// the stage's flags on `app` (bound to variables it owns) and returns the function that runs the
// stage once the flags are parsed. StageMain handles --help, --describe (the one-line summary
// the front prints), flag errors (exit 2) and Error / std::exception (one line
// "bodyspace <stage>: error: ..." on stderr, exit 1).
using StageSetup = std::function<std::function<int()>(CLI::App& app)>;
int StageMain(int argc, char** argv, const std::string& stage, const std::string& summary,
              const StageSetup& setup);

// The store named by --store (either form) in the arguments, else ArtifactStore::DefaultRoot().
std::string SessionStoreFromArguments(int argc, char** argv);

// A CLI11 transform for options that name an input artifact or a file in one: ids and tags of
// the session store are replaced by the stored artifact's checkout (ResolveArtifactInput).
CLI::Validator ArtifactInput();

// The directory of the running executable (/proc/self/exe), where the front finds the stage
// executables and `regress` the stages it runs; "." when it cannot be read.
std::filesystem::path ExecutableDirectory();

// The command line as given, for manifests.
std::string CommandLine(int argc, char** argv);
// The command line of the running stage (set by StageMain).
const std::string& CurrentCommandLine();

}  // namespace bodyspace::io
