#include "io/stage.h"

#include <spdlog/spdlog.h>

#include <cstdio>
#include <cstring>
#include <exception>
#include <iostream>

#include "io/artifact_store.h"
#include "io/error.h"
#include "io/isa_world.h"

namespace bodyspace::io {
namespace {
std::string& CommandLineStorage() {
  static std::string s;
  return s;
}

std::string QuoteArg(const std::string& a) {
  if (!a.empty() && a.find_first_of(" \t\"'\\$") == std::string::npos) return a;
  std::string q = "'";
  for (char c : a) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}
}  // namespace

std::string SessionStoreFromArguments(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--store" && i + 1 < argc) return argv[i + 1];
    if (a.rfind("--store=", 0) == 0) return a.substr(8);
  }
  return ArtifactStore::DefaultRoot().string();
}

CLI::Validator ArtifactInput() {
  return CLI::Validator(
      [](std::string& value) -> std::string {
        try {
          value = ResolveArtifactInput(value);
          return {};
        } catch (const std::exception& e) {
          return e.what();
        }
      },
      "", "ARTIFACT");
}

std::filesystem::path ExecutableDirectory() {
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path(".") : self.parent_path();
}

std::string CommandLine(int argc, char** argv) {
  std::string s;
  for (int i = 0; i < argc; ++i) s += (i ? " " : "") + QuoteArg(argv[i]);
  return s;
}

const std::string& CurrentCommandLine() { return CommandLineStorage(); }

int StageMain(int argc, char** argv, const std::string& stage, const std::string& summary,
              const StageSetup& setup) {
  CommandLineStorage() = CommandLine(argc, argv);
  const std::string prefix = "bodyspace " + stage;
  if (argc == 2 && std::strcmp(argv[1], "--describe") == 0) {
    std::cout << summary << "\n";
    return 0;
  }
  spdlog::set_pattern("[%H:%M:%S] %v");
  try {
    CLI::App app(summary, prefix);
    app.set_help_flag("-h,--help", "Print this help and exit");
    // The store is known before the stage's own flags are parsed, so that their values (ids
    // and tags of inputs) can be resolved against it.
    std::string store = SessionStoreFromArguments(argc, argv);
    app.add_option("--store", store,
                   "artifact store that registers what this stage writes and resolves ids and "
                   "tags given as inputs (default $BODYSPACE_STORE or ./.bodyspace/store; "
                   "'none' to register nothing)");
    SetSessionStore(store == "none" ? std::filesystem::path() : std::filesystem::path(store));
    // Refuses to run when an object file's alignment assumption does not hold (io/isa_world.h).
    CheckIsaFirewall();
    std::function<int()> run = setup(app);
    try {
      app.parse(argc, argv);
    } catch (const CLI::CallForHelp&) {
      std::cout << app.help();
      return 0;
    } catch (const CLI::ParseError& e) {
      std::cerr << prefix << ": error: " << e.what() << " (see --help)\n";
      return 2;
    }
    return run();
  } catch (const Error& e) {
    std::cerr << prefix << ": error: " << e.what() << "\n";
  } catch (const std::bad_alloc&) {
    std::cerr << prefix << ": error: out of memory\n";
  } catch (const std::exception& e) {
    std::cerr << prefix << ": error: " << e.what() << "\n";
  }
  return 1;
}

}  // namespace bodyspace::io
