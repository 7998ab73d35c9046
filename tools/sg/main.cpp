// sg: the command-line front of the scene graph. Subcommands share the
// engine and the output formats; see docs/SEMANTICS.md "Commands" and `sg --help`.

#include <cstring>
#include <iostream>
#include <string_view>

#include "cli.hpp"

namespace sg::tools {
int eval_main(int argc, char** argv);
int echo_main(int argc, char** argv);
int dot_main(int argc, char** argv);
int record_main(int argc, char** argv);
int replay_main(int argc, char** argv);
int status_main(int argc, char** argv);
int plugin_check_main(int argc, char** argv);
}

namespace {

constexpr const char* kUsage = R"(usage: sg <command> [options]

Commands:
  eval    evaluate a pose log offline, deterministically, with the engine of the service
  echo    print the live scene graph of a cell (from sgd, over DDS)
  dot     render the live scene graph with Graphviz, again on every change
  record  write the live pose stream of a cell as a pose log
  replay  publish a pose log as a live pose stream
  status  print sgd's status of a cell: cycles, overruns, step() time, errors, stale objects
  plugin-check  check a plugin against the plugin contract: ABI, parameters, and in a child
          process zero allocations, determinism, time per call, errors, crashes of evaluate

Run 'sg <command> --help' for the options of one command.
)";

}  // namespace

static int run_tool(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << kUsage;
    return sg::cli::kExitBadInput;
  }
  const std::string_view command = argv[1];
  if (command == "--help" || command == "-h" || command == "help") {
    std::cout << kUsage;
    return sg::cli::kExitOk;
  }
  if (command == "eval") return sg::tools::eval_main(argc - 1, argv + 1);
  if (command == "echo") return sg::tools::echo_main(argc - 1, argv + 1);
  if (command == "dot") return sg::tools::dot_main(argc - 1, argv + 1);
  if (command == "record") return sg::tools::record_main(argc - 1, argv + 1);
  if (command == "replay") return sg::tools::replay_main(argc - 1, argv + 1);
  if (command == "status") return sg::tools::status_main(argc - 1, argv + 1);
  if (command == "plugin-check") return sg::tools::plugin_check_main(argc - 1, argv + 1);
  std::cerr << "sg: unknown command '" << command << "'\n" << kUsage;
  return sg::cli::kExitBadInput;
}

int main(int argc, char** argv) { return sg::cli::guarded_main("sg", run_tool, argc, argv); }
