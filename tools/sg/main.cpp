// sg: the command-line front of the scene graph. Subcommands share the
// engine and the output formats; see docs/SEMANTICS.md "Commands" and `sg --help`.

#include <string>
#include <string_view>
#include <vector>

#include "sg/io/cli.hpp"
#include "sg/io/command_line.hpp"
#include "sg/suggest.hpp"

namespace sg::tools {
int eval_main(int argc, char** argv);
int check_main(int argc, char** argv);
int segment_main(int argc, char** argv);
int learn_main(int argc, char** argv);
int task_main(int argc, char** argv);
int echo_main(int argc, char** argv);
int dot_main(int argc, char** argv);
int record_main(int argc, char** argv);
int replay_main(int argc, char** argv);
int status_main(int argc, char** argv);
int watch_main(int argc, char** argv);
int web_main(int argc, char** argv);
int plugin_check_main(int argc, char** argv);
}

namespace {

struct Command {
  const char* name;
  const char* summary;
  int (*run)(int, char**);
};

constexpr Command kCommands[] = {
    {"eval", "evaluate a pose log offline, deterministically, with the engine of the service",
     sg::tools::eval_main},
    {"check", "check a condition or an action's pre/post against a pose log's graph, and say why not",
     sg::tools::check_main},
    {"segment", "cut a demonstration's pose log into actions: when, which gripper and objects, their effects",
     sg::tools::segment_main},
    {"learn", "learn operators (pre and effects) from demonstrations' pose logs, as an actions file",
     sg::tools::learn_main},
    {"task", "keep a demonstration as a task (learn), and follow a new execution of it step by step (follow)",
     sg::tools::task_main},
    {"echo", "print the live scene graph of a cell (from sgd, over DDS)", sg::tools::echo_main},
    {"dot", "render the live scene graph with Graphviz, again on every change", sg::tools::dot_main},
    {"record", "write the live pose stream of a cell as a pose log", sg::tools::record_main},
    {"replay", "publish a pose log as a live pose stream", sg::tools::replay_main},
    {"status", "print sgd's status of a cell: cycles, overruns, step() time, errors, stale objects",
     sg::tools::status_main},
    {"watch", "wait until a condition holds in a live cell (sgd's check and watch services)", sg::tools::watch_main},
    {"web", "serve a live view of cells in the browser: graph, events, conditions, status, JSON",
     sg::tools::web_main},
    {"plugin-check",
     "check a plugin against the plugin contract: ABI, parameters, and in a child process zero "
     "allocations, determinism, time per call, errors, crashes of evaluate",
     sg::tools::plugin_check_main},
};

// `sg <command> ...`: the first argument names the command; everything
// after it is the command's own command line, which it parses itself (its
// argv[0] is the command's name). sg's own command line is only --help.
int run_tool(int argc, char** argv) {
  sg::cli::CommandLine line("sg", "sg: the command-line front of the scene graph.\nRun 'sg <command> --help' for the options of one command.");
  CLI::App& app = line.app();
  for (const Command& c : kCommands) app.add_subcommand(c.name, c.summary);
  if (argc < 2) return line.usage_error("a command is required (eval, echo, dot, ...: see 'sg --help')");
  const std::string_view first = argv[1];
  for (const Command& c : kCommands) {
    if (first == c.name) return c.run(argc - 1, argv + 1);
  }
  if (first.empty() || first[0] != '-') {
    std::vector<std::string_view> names;
    for (const Command& c : kCommands) names.emplace_back(c.name);
    return line.usage_error("unknown command '" + std::string(first) + "'" + sg::did_you_mean(first, names));
  }
  // --help, or an option sg does not have.
  if (const auto exit = line.parse(2, argv)) return *exit;
  return line.usage_error("a command is required (eval, echo, dot, ...: see 'sg --help')");
}

}  // namespace

int main(int argc, char** argv) { return sg::cli::guarded_main("sg", run_tool, argc, argv); }
