// sg task: a task taught by one demonstration and followed in a new
// execution (docs/DEMONSTRATION.md "Following a taught task").
//   sg task learn DEMO.jsonl --out TASK.toml
//   sg task follow TASK.toml --poses LOG.jsonl [--map a=b,...]
//   sg task follow TASK.toml --cell NAME [--map a=b,...]   (live)
// Both cut their logs as sg segment does (demonstration_log.hpp; live:
// live_actions.hpp); follow checks each step's precondition on the graph
// before the execution's matching action and its effects on the graph
// after it, in the condition language (sg/conditions), with what is missing
// and present when not.

#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include "demonstration_log.hpp"
#include "live_actions.hpp"
#include "log_run.hpp"
#include "sg/conditions/evaluate.hpp"
#include "sg/conditions/graph.hpp"
#include "sg/config/toml_reader.hpp"
#include "sg/demonstration/task.hpp"
#include "sg/io/cli.hpp"
#include "sg/io/command_line.hpp"
#include "sg/io/graph_format.hpp"

namespace sg::tools {
namespace {

constexpr const char* kLearnDescription = R"(Keeps a demonstration as a task: its actions, cut as 'sg segment' cuts
them, as steps in order, each with its objects, its precondition (the facts
among its objects and gripper just before it, and not its effects) and its
effects, in the condition language (docs/CONDITIONS.md). Exit 0, 2 on bad
arguments, a bad config or an unreadable log, 1 when the demonstration has
no action.)";

constexpr const char* kFollowDescription = R"(Follows a new execution of a taught task, step by step: the execution's
pose log is cut into actions as 'sg segment' cuts it, and step k of the task
is held against the execution's k-th action — the demonstrated objects mapped
onto the executed ones (--map, else the held object onto the held one, the
gripper onto the gripper, and each other object onto the one object of its
type the action touched) — its precondition on the graph just before the
action, its effects on the graph just after. Prints each step's verdict,
and what is missing or present when it fails. Exit 0 when every step was
done with its precondition and effects, 1 at the first that was not (not
done, not mappable, precondition or effects not holding), 2 on bad
arguments, a bad config, task or log.
With --cell NAME instead of --poses: follows the live cell (sgd's graph,
cut as 'sg segment --cell' cuts it) and holds each action against its step
as it ends; between actions, once the next step's objects are mapped (by
--map or by the steps done), says whether its precondition holds on the
graph now, and why not, each time that changes. Ends with the last step
(exit 0), at the first step not done as taught (1), or at --timeout or a
signal with the step it is at not done (1).)";

struct LearnOptions {
  LogOptions log;
  std::filesystem::path out;
};

struct FollowOptions {
  LogOptions log;
  LiveCellOptions live;
  std::filesystem::path task;
  std::string map;
};

int learn(const LearnOptions& o) {
  std::optional<CellModel> model = o.log.load_cell("sg task learn");
  if (!model) return cli::kExitBadInput;
  const std::optional<SegmentedLog> s = segment_log("sg task learn", o.log.poses, *model, o.log.period_for(*model));
  if (!s) return cli::kExitBadInput;
  const demo::Task task = demo::task_of(s->segmentation, s->types, o.log.poses.filename().string());
  if (task.steps.empty()) {
    std::cerr << "sg task learn: " << o.log.poses.string() << ": no action to keep as a step\n";
    return cli::kExitFailure;
  }
  std::ofstream file(o.out);
  file << demo::to_toml(task);
  if (!file) {
    std::cerr << "sg task learn: " << o.out.string() << ": cannot write\n";
    return cli::kExitFailure;
  }
  std::cerr << "sg task learn: " << task.steps.size() << (task.steps.size() == 1 ? " step" : " steps") << " -> "
            << o.out.string() << '\n';
  return cli::kExitOk;
}

// The task file; its problems said with the file and line.
std::optional<demo::Task> read_task(const std::filesystem::path& file, const CellModel& model) {
  const Expected<std::string> text = config::read_toml_file(file, "a task file");
  if (!text) {
    std::cerr << "sg task follow: " << text.error().message << '\n';
    return std::nullopt;
  }
  config::TomlReader r(file, config::ErrorPolicy::kCollect);
  demo::Task task;
  try {
    const std::optional<toml::table> doc = r.parse(*text);
    if (doc) {
      r.check_keys(*doc, "", {"task", "step"});
      if (const auto* t = doc->get("task")) {
        if (const toml::table* tt = r.table(*t, "task")) {
          r.check_keys(*tt, "task", {"demonstration", "types"});
          if (const auto* d = tt->get("demonstration")) task.demonstration = r.string(*d, "task.demonstration").value_or("");
          if (const auto* ty = tt->get("types")) {
            if (const toml::table* types = r.table(*ty, "task.types")) {
              for (const auto& [id, v] : *types) {
                const std::string field = "task.types." + std::string(id.str());
                if (auto name = r.string(v, field)) {
                  if (!model.find_type(*name)) r.error(v, field, "unknown type '" + *name + "'");
                  task.types[std::string(id.str())] = *name;
                }
              }
            }
          }
        }
      }
      if (const auto* steps = doc->get("step")) {
        if (const toml::array* list = r.tables(*steps, "step")) {
          for (std::size_t i = 0; i < list->size(); ++i) {
            const toml::table& t = *(*list)[i].as_table();
            const std::string where = "step[" + std::to_string(i + 1) + "]";
            r.check_keys(t, where, {"gripper", "held", "objects", "pre", "post"});
            demo::Step s;
            if (const auto* n = t.get("gripper")) s.gripper = r.string(*n, where + ".gripper").value_or("");
            if (const auto* n = t.get("held")) s.held = r.string(*n, where + ".held").value_or("");
            if (const auto* n = t.get("objects")) {
              if (const toml::array* a = r.array(*n, where + ".objects")) {
                for (const auto& v : *a) s.objects.push_back(r.string(v, where + ".objects").value_or(""));
              }
            }
            for (auto [key, field_text] : {std::pair{"pre", &s.pre}, std::pair{"post", &s.post}}) {
              const toml::node* n = r.required(t, where, key, "a condition");
              if (n == nullptr) continue;
              *field_text = r.string(*n, where + "." + key).value_or("");
              cond::Problem problem;
              if (!cond::parse_condition(*field_text, model, &problem)) {
                r.error(*n, where + "." + key, cond::describe(problem, *field_text, "the condition"));
              }
            }
            task.steps.push_back(std::move(s));
          }
        }
      }
    }
  } catch (const config::ReadError&) {
    // A fail() stopped the reading; the message has it.
  }
  if (r.failed()) {
    std::cerr << "sg task follow: " << r.message() << '\n';
    return std::nullopt;
  }
  if (task.steps.empty()) {
    std::cerr << "sg task follow: " << file.string() << ": no [[step]]\n";
    return std::nullopt;
  }
  return task;
}

// The condition graph of `graph`, its objects typed by `types`.
cond::Graph graph_of(const CellModel& model, const demo::Graph& graph, const std::map<std::string, std::string>& types) {
  cond::Graph g(model);
  for (const io::NamedTriplet& t : graph) {
    for (const std::string* id : {&t.subject, &t.object}) {
      if (g.find(*id)) continue;
      const auto type = types.find(*id);
      const std::optional<TypeId> tid = type == types.end() ? std::nullopt : model.find_type(type->second);
      if (tid) g.add_object(*id, *tid);
    }
    if (const std::optional<RelationId> r = model.find_relation(t.relation)) g.add(t.subject, *r, t.object);
  }
  return g;
}

std::optional<std::map<std::string, std::string>> parse_map(const std::string& text) {
  std::map<std::string, std::string> out;
  std::istringstream parts(text);
  for (std::string part; std::getline(parts, part, ',');) {
    const std::size_t eq = part.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == part.size()) return std::nullopt;
    out[part.substr(0, eq)] = part.substr(eq + 1);
  }
  return out;
}

// Step by step, the execution's actions held against the task's steps:
// offline over a log's actions, live as sg segment --cell cuts them.
class TaskFollower {
 public:
  TaskFollower(const CellModel& model, const demo::Task& task, std::map<std::string, std::string> given,
               std::string task_name)
      : model_(model), task_(task), mapping_(std::move(given)), task_name_(std::move(task_name)) {}

  // The execution's next action, as the next step. An exit code when the
  // following is over: 0 the last step is done, 1 this one was not done
  // as taught.
  std::optional<int> on_action(const demo::Action& action, const std::map<std::string, std::string>& types) {
    ++actions_;
    const std::size_t k = next_;
    const demo::Step& step = task_.steps[k];
    std::vector<std::string> problems;
    demo::map_step(step, action, task_.types, types, mapping_, problems);
    if (!problems.empty()) {
      std::cout << title(k) << ": its objects cannot be mapped onto action " << actions_ << "'s:\n";
      for (const std::string& p : problems) std::cout << "  " << p << '\n';
      return cli::kExitFailure;
    }
    std::string mapped;
    for (const std::string& id : step.objects) mapped += (mapped.empty() ? "" : ", ") + id + " -> " + mapping_[id];
    std::cout << title(k) << ", at t=" << io::format_time_text(action.start_ns) << " .. "
              << io::format_time_text(action.end_ns) << " (" << mapped << ")\n";
    for (const bool post : {false, true}) {
      const std::optional<cond::Answer> a =
          check(post ? step.post : step.pre, post ? action.after : action.before, types, mapping_);
      if (!a) return cli::kExitFailure;
      std::cout << "  " << (post ? "effects" : "precondition") << ": " << (a->holds ? "hold" : cond::explain(*a)) << '\n';
      if (!a->holds) return cli::kExitFailure;
    }
    std::cout.flush();
    told_.clear();
    if (++next_ < task_.steps.size()) return std::nullopt;
    std::cout << "followed: " << task_.steps.size() << (task_.steps.size() == 1 ? " step" : " steps") << " of "
              << task_name_ << " done, each with its precondition and effects";
    return cli::kExitOk;
  }

  // Live, while no action is under way: the next step's precondition on
  // the graph now, said when its verdict changes, once every object of
  // the step is mapped (by --map or by the steps done).
  void on_quiet_graph(const demo::Graph& graph, const std::map<std::string, std::string>& types) {
    if (next_ >= task_.steps.size()) return;
    const demo::Step& step = task_.steps[next_];
    for (const std::string& id : step.objects) {
      if (mapping_.count(id) == 0) return;
    }
    // The gripper, unless mapped, is the execution's of the same name.
    std::map<std::string, std::string> mapping = mapping_;
    if (!step.gripper.empty() && mapping.count(step.gripper) == 0) {
      const auto it = types.find(step.gripper);
      const auto taught = task_.types.find(step.gripper);
      if (it == types.end() || taught == task_.types.end() || it->second != taught->second) return;
      mapping[step.gripper] = step.gripper;
    }
    const std::optional<cond::Answer> a = check(step.pre, graph, types, mapping, false);
    if (!a) return;
    const std::string verdict = a->holds ? "holds" : "does not hold: " + cond::explain(*a);
    if (verdict == told_) return;
    told_ = verdict;
    std::cout << title(next_) << " next: its precondition " << verdict << '\n';
    std::cout.flush();
  }

  // The execution is over (its log ended, or live following stopped) before
  // the last step was done: 1, the step it is at said.
  int not_done() const {
    std::cout << title(next_) << ": not done: the execution has " << actions_ << (actions_ == 1 ? " action" : " actions")
              << '\n';
    return cli::kExitFailure;
  }

  [[nodiscard]] std::size_t actions() const noexcept { return actions_; }

 private:
  std::string title(std::size_t k) const {
    const demo::Step& step = task_.steps[k];
    return "step " + std::to_string(k + 1) + " of " + std::to_string(task_.steps.size()) +
           (step.held.empty() ? "" : " (" + step.gripper + " moves " + step.held + ")");
  }

  // `condition` mapped onto the execution's objects, on `graph`; nullopt
  // (said when `say`) when it cannot be read once mapped.
  std::optional<cond::Answer> check(const std::string& condition, const demo::Graph& graph,
                                    const std::map<std::string, std::string>& types,
                                    const std::map<std::string, std::string>& mapping, bool say = true) const {
    const std::string text = demo::renamed(condition, mapping);
    cond::Problem problem;
    const Expected<cond::Condition> c = cond::parse_condition(text, model_, &problem);
    if (!c) {
      if (say) std::cout << "  cannot be read once mapped: " << cond::describe(problem, text, "the condition") << '\n';
      return std::nullopt;
    }
    return cond::evaluate(*c, graph_of(model_, graph, types));
  }

  const CellModel& model_;
  const demo::Task& task_;
  std::map<std::string, std::string> mapping_;
  std::string task_name_;
  std::size_t next_ = 0;     // the step the execution is at
  std::size_t actions_ = 0;  // the execution's actions so far
  std::string told_;         // the next step's precondition as last said
};

int follow(const FollowOptions& o) {
  std::optional<CellModel> model = o.log.load_cell("sg task follow");
  if (!model) return cli::kExitBadInput;
  const std::optional<std::map<std::string, std::string>> given = parse_map(o.map);
  if (!given) {
    std::cerr << "sg task follow: --map: needs DEMONSTRATED=EXECUTED pairs separated by commas, not '" << o.map << "'\n";
    return cli::kExitBadInput;
  }
  const std::optional<demo::Task> task = read_task(o.task, *model);
  if (!task) return cli::kExitBadInput;
  TaskFollower follower(*model, *task, *given, o.task.filename().string());
  if (!o.live.cell.empty()) {
    std::map<std::string, std::string> types;
    std::optional<int> verdict;
    LiveCut live;
    live.types = &types;
    live.on_action = [&](const demo::Action& a) {
      verdict = follower.on_action(a, types);
      if (verdict == cli::kExitOk) std::cout << '\n';
      return !verdict.has_value();
    };
    live.on_quiet_graph = [&](const demo::Graph& g) { follower.on_quiet_graph(g, types); };
    std::cout << "following " << o.task.filename().string() << " (" << task->steps.size()
              << (task->steps.size() == 1 ? " step" : " steps") << ") on cell " << o.live.cell << '\n';
    std::cout.flush();
    const int exit = follow_live_cut("sg task follow", o.live, *model, live);
    if (exit != cli::kExitOk) return exit;
    return verdict ? *verdict : follower.not_done();
  }
  const std::optional<SegmentedLog> s = segment_log("sg task follow", o.log.poses, *model, o.log.period_for(*model));
  if (!s) return cli::kExitBadInput;
  const std::vector<demo::Action>& actions = s->segmentation.actions;
  for (const demo::Action& a : actions) {
    if (const std::optional<int> verdict = follower.on_action(a, s->types)) {
      if (*verdict == cli::kExitOk && actions.size() > follower.actions()) {
        std::cout << "; " << actions.size() - follower.actions() << " more actions after";
      }
      if (*verdict == cli::kExitOk) std::cout << '\n';
      return *verdict;
    }
  }
  return follower.not_done();
}

}  // namespace

int task_main(int argc, char** argv) {
  const std::string which = argc >= 2 ? argv[1] : "";
  if (which == "learn") {
    LearnOptions o;
    cli::CommandLine line("sg task learn", kLearnDescription);
    CLI::App& app = line.app();
    add_log_options(app, o.log, "the demonstration's pose log");
    app.add_option("--out", o.out, "the task file to write")->required()->option_text("TASK.toml");
    if (const auto exit = line.parse(argc - 1, argv + 1)) return *exit;
    return learn(o);
  }
  if (which == "follow") {
    FollowOptions o;
    cli::CommandLine line("sg task follow", kFollowDescription);
    CLI::App& app = line.app();
    app.add_option("task", o.task, "the task file (sg task learn)")->required()->option_text("TASK.toml");
    CLI::Option* poses = add_log_options(app, o.log, "the execution's pose log (or --cell)", false);
    CLI::Option* cell = add_live_cell_options(app, o.live);
    cell->excludes(poses);
    app.add_option("--map", o.map, "demonstrated objects onto executed ones: cube_1=part_7,...")->option_text("A=B,...");
    if (const auto exit = line.parse(argc - 1, argv + 1)) return *exit;
    if (poses->count() == 0 && cell->count() == 0) {
      std::cerr << "sg task follow: --poses LOG.jsonl or --cell NAME is required (see 'sg task follow --help')\n";
      return cli::kExitBadInput;
    }
    return follow(o);
  }
  if (which == "-h" || which == "--help") {
    std::cout << "sg task learn DEMO.jsonl --out TASK.toml   keep a demonstration as a task\n"
                 "sg task follow TASK.toml --poses LOG.jsonl   follow a new execution of it\n"
                 "sg task follow TASK.toml --cell NAME         ... live, as it is done\n"
                 "Run 'sg task learn --help' or 'sg task follow --help' for their options.\n";
    return cli::kExitOk;
  }
  std::cerr << "sg task: learn or follow, not '" << which << "' (see 'sg task --help')\n";
  return cli::kExitBadInput;
}

}  // namespace sg::tools
