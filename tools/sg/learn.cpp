// sg learn: operators learned from demonstrations (docs/DEMONSTRATION.md
// "Learning operators"): each log cut into actions as sg segment cuts it
// (demonstration_log.hpp), the actions lifted and grouped by
// demo::learn(), written as an actions file sg check and sgd read.

#include <algorithm>
#include <cctype>
#include <fstream>
#include <iostream>
#include <string>
#include <variant>
#include <vector>

#include "demonstration_log.hpp"
#include "log_run.hpp"
#include "sg/conditions/action.hpp"
#include "sg/demonstration/learn.hpp"
#include "sg/io/cli.hpp"
#include "sg/io/command_line.hpp"

namespace sg::tools {
namespace {

constexpr const char* kDescription = R"(Learns operators from demonstrations. Each pose log is cut into actions as
'sg segment' cuts it; each action is lifted to variables (the held object
?x, the other objects it touched ?y, ?z, ..., the gripper ?g, typed by the
log's types); actions whose lifted effects unify are one operator, whose
precondition is what held before in every one of its examples (with each
literal's support, in a comment), and not its added effects; its effects
are its post. Named from the effects where the name is plain (pick,
take_off, tilt, place_on, joined with _and_), action_N otherwise. Written
as an actions file ([[action]] tables, docs/CONDITIONS.md), checked by
loading it back against the cell, so that 'sg check --actions FILE' and
sgd use the operators unchanged.
Exit 0 on success, 2 on bad arguments, a bad config or an unreadable log, 1
when nothing could be learned.)";

struct Options {
  LogOptions log;  // its poses unused: the logs are positional
  std::vector<std::filesystem::path> demos;
  std::filesystem::path out;
  std::filesystem::path pddl;  // "" none
  std::size_t min_examples = 1;
};

// DOMAIN.pddl -> DOMAIN.problem.pddl, beside it.
std::filesystem::path problem_path(const std::filesystem::path& domain) {
  std::filesystem::path p = domain;
  return p.replace_extension(".problem.pddl");
}

bool write_file(const std::filesystem::path& path, const std::string& text) {
  std::ofstream file(path);
  file << text;
  if (file) return true;
  std::cerr << "sg learn: " << path.string() << ": cannot write\n";
  return false;
}

std::variant<Options, int> parse_options(int argc, char** argv) {
  Options o;
  cli::CommandLine line("sg learn", kDescription);
  CLI::App& app = line.app();
  app.add_option("demos", o.demos, "the demonstrations' pose logs")->required()->option_text("DEMO.jsonl...");
  app.add_option("--config", o.log.config, "the cell (types, plugins, thresholds, tables, [segment])")
      ->option_text("CELL.toml");
  app.add_option("--out", o.out, "the actions file to write ('-': standard output)")->required()->option_text("FILE.toml");
  app.add_option("--pddl", o.pddl,
                 "also a PDDL domain (STRIPS, typing, negative preconditions),\n"
                 "and beside it DOMAIN.problem.pddl: the first demonstration's\n"
                 "initial and final states")
      ->option_text("DOMAIN.pddl");
  app.add_option("--min-examples", o.min_examples, "operators with fewer examples are dropped (default 1)")
      ->option_text("N")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1000000}));
  if (const auto exit = line.parse(argc, argv)) return *exit;
  return o;
}

int run(const Options& o) {
  std::optional<CellModel> model = o.log.load_cell("sg learn");
  if (!model) return cli::kExitBadInput;
  std::vector<demo::Example> examples;
  std::optional<SegmentedLog> first;
  for (const std::filesystem::path& demo : o.demos) {
    const std::optional<SegmentedLog> s = segment_log("sg learn", demo, *model, o.log.period_for(*model));
    if (!s) return cli::kExitBadInput;
    if (!first) first = s;
    for (std::size_t i = 0; i < s->segmentation.actions.size(); ++i) {
      examples.push_back({s->segmentation.actions[i], s->types, demo.filename().string() + ", action " + std::to_string(i + 1)});
    }
  }
  const std::vector<demo::Operator> ops = demo::learn(examples, {o.min_examples, "holding"});
  std::cerr << "sg learn: " << examples.size() << (examples.size() == 1 ? " action" : " actions") << " in "
            << o.demos.size() << (o.demos.size() == 1 ? " demonstration" : " demonstrations") << ", "
            << ops.size() << (ops.size() == 1 ? " operator" : " operators") << '\n';
  if (ops.empty()) {
    std::cerr << "sg learn: nothing to learn (no action with effects and at least " << o.min_examples
              << (o.min_examples == 1 ? " example" : " examples") << ")\n";
    return cli::kExitFailure;
  }
  const std::string text = demo::to_actions_toml(ops);
  // What is written must load as the cell's actions do.
  if (Expected<cond::CellConditions> back = cond::parse_conditions(text, "learned actions", *model); !back) {
    std::cerr << "sg learn: the learned operators do not load against the cell: " << back.error().message << '\n';
    return cli::kExitFailure;
  }
  if (o.out == "-") {
    std::cout << text;
  } else if (!write_file(o.out, text)) {
    return cli::kExitFailure;
  }
  if (!o.pddl.empty()) {
    const demo::Segmentation& s = first->segmentation;
    const demo::Graph& goal = s.actions.empty() ? s.initial : s.actions.back().after;
    const demo::Graph states[] = {s.initial, goal};
    std::string name = model->config().name;
    std::replace_if(name.begin(), name.end(), [](char c) { return !std::isalnum(static_cast<unsigned char>(c)) && c != '_'; }, '_');
    if (!write_file(o.pddl, demo::to_pddl_domain(ops, name, first->types, states)) ||
        !write_file(problem_path(o.pddl), demo::to_pddl_problem(name, name + "_demonstration", s.initial, goal, first->types))) {
      return cli::kExitFailure;
    }
  }
  return cli::kExitOk;
}

}  // namespace

int learn_main(int argc, char** argv) {
  auto options = parse_options(argc, argv);
  if (const int* exit = std::get_if<int>(&options)) return *exit;
  return run(std::get<Options>(options));
}

}  // namespace sg::tools
