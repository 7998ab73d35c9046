// sg check: whether a condition, or an action's pre- or post-condition,
// holds in the graph of a pose log at given times — and, where it does not,
// why (docs/CONDITIONS.md). The log is run as sg eval runs it (log_run.hpp);
// the graph at T is the one after the last cycle at or before T.

#include <algorithm>
#include <iostream>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "log_run.hpp"
#include "sg/cell_model.hpp"
#include "sg/conditions/action.hpp"
#include "sg/conditions/condition.hpp"
#include "sg/conditions/evaluate.hpp"
#include "sg/config/toml_reader.hpp"
#include "sg/io/cli.hpp"
#include "sg/io/command_line.hpp"
#include "sg/io/graph_format.hpp"
#include "sg/io/time_text.hpp"
#include "sg/scene_state.hpp"
#include "sg/suggest.hpp"

namespace sg::tools {
namespace {


constexpr const char* kDescription = R"sg(Checks a condition against the scene graph of a pose log, offline: whether it
holds at each time given, with the bindings of its free variables, and where
it does not hold, why: the atoms missing, the atoms present that must not be,
each with the measures of the plugin that decides it ("gap 120 mm > 5 mm
(create)"), and the nearest binding (docs/CONDITIONS.md has the language). Or an action's
precondition (or with --post its effects): --action stack cube_1 cube_2 binds
the action's parameters in order; those left out at the end are free.
The log runs as in 'sg eval' (same cycles, same engine); the graph at T is the
one after the last cycle at or before T; without --at, at the end of the log.
Output, text (default): per time a line 't=1.000 CONDITION: holds' or
'... does not hold' with the reasons indented below; json: one object per
time. Exit 0 when it holds at every time, 1 when it does not at some time,
2 on bad arguments, a bad config, condition or actions file, or an unreadable
log.)sg";

struct Options {
  LogOptions log;
  std::filesystem::path actions;  // "" : the cell's [cell] actions
  std::vector<std::int64_t> at_ns;  // sorted; empty: the end of the log
  std::string condition;
  std::vector<std::string> action;  // name, then its arguments
  bool post = false;
  std::size_t max_bindings = 16;
  io::Format format = io::Format::kText;
};

std::variant<Options, int> parse_options(int argc, char** argv) {
  Options o;
  std::string at_text;
  cli::CommandLine line("sg check", kDescription);
  CLI::App& app = line.app();
  app.add_option("condition", o.condition,
                 "the condition, e.g. \"on_top_of(?x:cube, cube_2), not held(?x)\"\n"
                 "(quote it for the shell)")
      ->option_text("CONDITION");
  app.add_option("--action", o.action,
                 "an action of the cell's actions file and its arguments,\n"
                 "in the order of its parameters: --action stack cube_1 cube_2")
      ->expected(1, -1)
      ->option_text("NAME [ARG...]");
  app.add_flag("--post", o.post, "with --action: its effects (post) instead of its precondition");
  add_log_options(app, o.log, "the pose log");
  app.add_option("--actions", o.actions,
                 "the actions file; default: the one the cell's [cell] actions names")
      ->option_text("FILE.toml");
  const CLI::Option* at = cli::add_time_list_option(app, "--at", at_text,
                                                    "the times to check at (seconds, exactly);\n"
                                                    "default: the end of the log");
  app.add_option("--max-bindings", o.max_bindings, "at most this many bindings listed (all counted); default 16")
      ->check(CLI::Range(std::size_t{0}, std::size_t{100000}))
      ->option_text("N");
  cli::add_format_option(app, o.format);
  if (const auto exit = line.parse(argc, argv)) return *exit;
  if (o.condition.empty() == o.action.empty()) {
    return line.usage_error(o.condition.empty() ? "a condition or --action NAME [ARG...] is required"
                                                : "a condition or --action, not both");
  }
  if (o.post && o.action.empty()) return line.usage_error("--post needs --action");
  if (at->count() > 0) {
    o.at_ns = cli::parse_time_list(at_text).value();  // time_list() checked it
    std::sort(o.at_ns.begin(), o.at_ns.end());
  }
  return o;
}

// What is checked: a condition, or an action's pre or post with its arguments.
struct Query {
  std::string title;  // "on_top_of(?x, cube_2)", "stack(cube_1, cube_2) pre"
  const cond::Condition* condition = nullptr;
  const cond::Action* action = nullptr;
  std::vector<std::string> args;
  bool post = false;
};

nlohmann::ordered_json answer_json(const cond::Answer& a) {
  nlohmann::ordered_json literals = nlohmann::ordered_json::array();
  for (const auto& l : a.literals) literals.push_back({{"literal", l.text}, {"holds", l.holds}});
  nlohmann::ordered_json reasons = nlohmann::ordered_json::array();
  for (const auto& r : a.reasons) {
    if (!r.why.empty()) reasons.push_back({{"atom", r.atom}, {"must_hold", r.must_hold}, {"why", r.why}});
  }
  return {{"holds", a.holds},       {"variables", a.variables}, {"bindings", a.bindings},
          {"binding_count", a.binding_count}, {"nearest", a.nearest},     {"literals", literals},
          {"missing", a.missing},   {"present", a.present},     {"reasons", reasons},
          {"warnings", a.warnings}};
}

void print_answer(const Options& o, const Query& q, std::int64_t t, const cond::Answer& a) {
  if (o.format == io::Format::kJson) {
    nlohmann::ordered_json j = {{"query", q.title}};
    const nlohmann::ordered_json answer = answer_json(a);
    for (const auto& [key, value] : answer.items()) j[key] = value;
    // The time first, printed exactly (nlohmann would round it to a double).
    std::cout << "{\"t\": " << io::format_time_json(t) << ", "
              << j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace).substr(1) << '\n';
    return;
  }
  std::string text = cond::explain(a);
  std::cout << "t=" << io::format_time_text(t) << " " << q.title << ": " << text << '\n';
}

int run(const Options& o) {
  std::optional<CellModel> model = o.log.load_cell("sg check");
  if (!model) return cli::kExitBadInput;

  Query q;
  std::optional<cond::Condition> condition;
  Expected<cond::CellConditions> conditions = cond::CellConditions{};
  if (!o.condition.empty()) {
    cond::Problem problem;
    Expected<cond::Condition> c = cond::parse_condition(o.condition, *model, &problem);
    if (!c) {
      std::cerr << "sg check: " << cond::describe(problem, o.condition, "the condition") << '\n';
      return cli::kExitBadInput;
    }
    condition = std::move(*c);
    q.condition = &*condition;
    q.title = o.condition;
  } else {
    conditions = o.actions.empty() ? cond::load_cell_conditions(*model) : cond::load_conditions(o.actions, *model);
    if (!conditions) {
      std::cerr << "sg check: " << conditions.error().message << '\n';
      return cli::kExitBadInput;
    }
    if (conditions->file.empty()) {
      std::cerr << "sg check: " << o.log.config.string()
                << " names no actions file ([cell] actions = \"FILE\"); give one with --actions\n";
      return cli::kExitBadInput;
    }
    q.action = conditions->find_action(o.action.front());
    if (q.action == nullptr) {
      std::vector<std::string_view> names;
      for (const cond::Action& a : conditions->actions) names.emplace_back(a.name);
      std::cerr << "sg check: " << conditions->file.string() << " has no action '" << o.action.front() << "'"
                << did_you_mean(o.action.front(), names) << "; its actions: " << config::join(names) << '\n';
      return cli::kExitBadInput;
    }
    q.args.assign(o.action.begin() + 1, o.action.end());
    if (const Expected<Ok> fit = cond::check_arguments(*q.action, q.args); !fit) {
      std::cerr << "sg check: " << fit.error().message << '\n';
      return cli::kExitBadInput;
    }
    q.post = o.post;
    q.title = q.action->name + "(" + config::join(std::vector<std::string_view>(q.args.begin(), q.args.end())) + ") " +
              (o.post ? "post" : "pre");
  }

  const std::int64_t period_ns = o.log.period_for(*model);
  std::optional<LogRun> log = LogRun::load("sg check", o.log.poses, *model, period_ns);
  if (!log) return cli::kExitBadInput;
  if (log->empty()) {
    std::cerr << "sg check: " << o.log.poses.string() << ": no valid frame\n";
    return cli::kExitBadInput;
  }
  SceneState state(*model);
  state.set_period_ns(period_ns);
  bool all_hold = true;
  std::optional<std::string> failure;  // an argument the graph cannot take (a type mismatch)
  auto check = [&](std::int64_t t) {
    const cond::Graph graph = cond::Graph::of(state);
    Expected<cond::Answer> a = q.action != nullptr ? cond::check_action(*q.action, q.post, q.args, graph, o.max_bindings)
                                                   : Expected<cond::Answer>(cond::evaluate(*q.condition, graph, {}, o.max_bindings));
    if (!a) {
      if (!failure) failure = a.error().message;
      return;
    }
    cond::add_reasons(*a, state);
    all_hold = all_hold && a->holds;
    print_answer(o, q, t, *a);
  };
  std::vector<std::int64_t> at = o.at_ns;
  const bool at_end = at.empty();
  AtTimes times(at, check);
  log->run(state, [&](std::int64_t t) { if (!at_end) times.until(t); }, nullptr);
  if (at_end) {
    check(log->last_time());
  } else {
    times.until(std::nullopt);
  }
  if (failure) {
    std::cerr << "sg check: " << *failure << '\n';
    return cli::kExitBadInput;
  }
  log->print_summary();
  return all_hold ? cli::kExitOk : cli::kExitFailure;
}

}  // namespace

int check_main(int argc, char** argv) {
  auto options = parse_options(argc, argv);
  if (const int* exit = std::get_if<int>(&options)) return *exit;
  return run(std::get<Options>(options));
}

}  // namespace sg::tools
