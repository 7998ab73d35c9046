// sg task: a task taught by one demonstration and followed in a new
// execution (docs/DEMONSTRATION.md "Following a taught task").
//   sg task learn DEMO.jsonl --out TASK.toml
//   sg task follow TASK.toml --poses LOG.jsonl [--map a=b,...]
// Both cut their logs as sg segment does (demonstration_log.hpp); follow
// checks each step's precondition on the graph before the execution's
// matching action and its effects on the graph after it, in the condition
// language (sg/conditions), with what is missing and present when not.

#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include "demonstration_log.hpp"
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
arguments, a bad config, task or log.)";

struct LearnOptions {
  LogOptions log;
  std::filesystem::path out;
};

struct FollowOptions {
  LogOptions log;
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
  const std::optional<SegmentedLog> s = segment_log("sg task follow", o.log.poses, *model, o.log.period_for(*model));
  if (!s) return cli::kExitBadInput;
  const std::vector<demo::Action>& actions = s->segmentation.actions;
  std::map<std::string, std::string> mapping = *given;
  for (std::size_t k = 0; k < task->steps.size(); ++k) {
    const demo::Step& step = task->steps[k];
    const std::string title = "step " + std::to_string(k + 1) + " of " + std::to_string(task->steps.size()) +
                              (step.held.empty() ? "" : " (" + step.gripper + " moves " + step.held + ")");
    if (k >= actions.size()) {
      std::cout << title << ": not done: the execution has " << actions.size()
                << (actions.size() == 1 ? " action" : " actions") << '\n';
      return cli::kExitFailure;
    }
    const demo::Action& action = actions[k];
    std::vector<std::string> problems;
    demo::map_step(step, action, task->types, s->types, mapping, problems);
    if (!problems.empty()) {
      std::cout << title << ": its objects cannot be mapped onto action " << k + 1 << "'s:\n";
      for (const std::string& p : problems) std::cout << "  " << p << '\n';
      return cli::kExitFailure;
    }
    std::string mapped;
    for (const std::string& id : step.objects) mapped += (mapped.empty() ? "" : ", ") + id + " -> " + mapping[id];
    std::cout << title << ", at t=" << io::format_time_text(action.start_ns) << " .. "
              << io::format_time_text(action.end_ns) << " (" << mapped << ")\n";
    for (const bool post : {false, true}) {
      const std::string text = demo::renamed(post ? step.post : step.pre, mapping);
      cond::Problem problem;
      const Expected<cond::Condition> c = cond::parse_condition(text, *model, &problem);
      if (!c) {
        std::cout << "  " << (post ? "effects" : "precondition") << ": cannot be read once mapped: "
                  << cond::describe(problem, text, "the condition") << '\n';
        return cli::kExitFailure;
      }
      const cond::Graph g = graph_of(*model, post ? action.after : action.before, s->types);
      const cond::Answer a = cond::evaluate(*c, g);
      std::cout << "  " << (post ? "effects" : "precondition") << ": " << (a.holds ? "hold" : cond::explain(a)) << '\n';
      if (!a.holds) return cli::kExitFailure;
    }
  }
  std::cout << "followed: " << task->steps.size() << (task->steps.size() == 1 ? " step" : " steps") << " of "
            << o.task.filename().string() << " done, each with its precondition and effects";
  if (actions.size() > task->steps.size()) std::cout << "; " << actions.size() - task->steps.size() << " more actions after";
  std::cout << '\n';
  return cli::kExitOk;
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
    add_log_options(app, o.log, "the execution's pose log");
    app.add_option("--map", o.map, "demonstrated objects onto executed ones: cube_1=part_7,...")->option_text("A=B,...");
    if (const auto exit = line.parse(argc - 1, argv + 1)) return *exit;
    return follow(o);
  }
  if (which == "-h" || which == "--help") {
    std::cout << "sg task learn DEMO.jsonl --out TASK.toml   keep a demonstration as a task\n"
                 "sg task follow TASK.toml --poses LOG.jsonl   follow a new execution of it\n"
                 "Run 'sg task learn --help' or 'sg task follow --help' for their options.\n";
    return cli::kExitOk;
  }
  std::cerr << "sg task: learn or follow, not '" << which << "' (see 'sg task --help')\n";
  return cli::kExitBadInput;
}

}  // namespace sg::tools
