#include "sg/conditions/action.hpp"

#include <algorithm>
#include <cctype>
#include <set>

#include "sg/config/toml_reader.hpp"
#include "sg/pose.hpp"
#include "sg/suggest.hpp"

namespace sg::cond {
namespace {

using config::TomlReader;

bool plain_name(std::string_view s) {
  if (s.empty() || std::isdigit(static_cast<unsigned char>(s.front())) != 0) return false;
  return std::all_of(s.begin(), s.end(),
                     [](char c) { return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_'; });
}

// A condition's problem as the config says it: FILE:LINE:COL (the column
// in the file), the field, the message, then the condition and a caret.
void condition_problem(TomlReader& r, const toml::node& at, std::string_view field, std::string_view text,
                       const Problem& p) {
  std::string caret(p.span.column > 0 ? p.span.column - 1 : 0, ' ');
  caret += "^" + std::string(p.span.length > 1 ? p.span.length - 1 : 0, '~');
  r.error_in_string(at, p.span.column, field, p.message + "\n  " + std::string(text) + "\n  " + caret);
}

// A free variable of `c` must be a parameter, of the parameter's type; it
// takes the parameter's type where the condition gives none.
std::optional<Problem> bind_params(Condition& c, const Action& a) {
  for (const std::uint32_t v : c.free_variables()) {
    Variable& var = c.variables[v];
    const auto p = std::find_if(a.params.begin(), a.params.end(), [&](const Action::Param& x) { return x.name == var.name; });
    if (p == a.params.end()) {
      return Problem{var.span, "?" + var.name + " is not a parameter of " + a.name +
                                   ": add it to params, or bind it with exists/forall"};
    }
    if (p->type && var.type && *p->type != *var.type) {
      return Problem{var.span, "?" + var.name + " is a " + p->type_name + " in params, not a " + var.type_name};
    }
    if (p->type) {
      var.type = p->type;
      var.type_name = p->type_name;
    }
  }
  return std::nullopt;
}

// The `name` of an [[action]] or a [[watch]] (`what`): there, plain, and
// the first of its kind in the file; else said, and nullopt.
std::optional<std::string> read_name(TomlReader& r, const toml::table& t, std::string_view field, const char* what,
                                     const char* example, std::set<std::string>& names) {
  const toml::node* name =
      r.required(t, field, "name", std::string("the ") + what + "'s name, as name = \"" + example + "\"");
  if (name == nullptr) return std::nullopt;
  std::optional<std::string> n = r.string(*name, config::field_of(field, "name"));
  if (!n) return std::nullopt;
  if (!plain_name(*n)) {
    r.error(*name, config::field_of(field, "name"), "'" + *n + "' is not a plain name (letters, digits, '_')");
    return std::nullopt;
  }
  if (!names.insert(*n).second) {
    r.error(*name, config::field_of(field, "name"), std::string("a second ") + what + " named '" + *n + "'");
    return std::nullopt;
  }
  return n;
}

void read_action(TomlReader& r, const toml::table& t, std::string_view field, const CellModel& model,
                 std::vector<Action>& out, std::set<std::string>& names) {
  r.check_keys(t, field, {"name", "params", "pre", "post"});
  Action a;
  a.line = config::line_of(t);
  std::optional<std::string> n = read_name(r, t, field, "action", "stack", names);
  if (!n) return;
  a.name = std::move(*n);
  const std::string where = "action." + a.name;
  std::vector<std::string_view> types;
  for (const ObjectType& ty : model.types()) types.emplace_back(ty.name);
  if (const toml::node* params = t.get("params")) {
    const toml::array* list = r.array(*params, where + ".params");
    if (list == nullptr) return;
    for (std::size_t i = 0; i < list->size(); ++i) {
      const std::string pf = config::index_of(where + ".params", i);
      const std::optional<std::string> p = r.string(*list->get(i), pf);
      if (!p) return;
      Action::Param param;
      const std::size_t colon = p->find(':');
      param.name = p->substr(1, colon == std::string::npos ? std::string::npos : colon - 1);
      if (p->empty() || p->front() != '?' || !plain_name(param.name)) {
        r.error(*list->get(i), pf, "'" + *p + "' is not a parameter: ?name or ?name:type");
        return;
      }
      if (colon != std::string::npos) {
        param.type_name = p->substr(colon + 1);
        param.type = model.find_type(param.type_name);
        if (!param.type) {
          r.error(*list->get(i), pf,
                  "unknown type '" + param.type_name + "'" + did_you_mean(param.type_name, types) +
                      "; the cell's types are " + config::join(types));
          return;
        }
      }
      if (std::any_of(a.params.begin(), a.params.end(), [&](const Action::Param& x) { return x.name == param.name; })) {
        r.error(*list->get(i), pf, "?" + param.name + " is a parameter twice");
        return;
      }
      a.params.push_back(std::move(param));
    }
  }
  for (const char* which : {"pre", "post"}) {
    const std::string cf = where + "." + which;
    const toml::node* node = r.required(t, field, which, std::string("the condition that must hold ") +
                                                            (std::string(which) == "pre" ? "before" : "after"));
    if (node == nullptr) return;
    const std::optional<std::string> text = r.string(*node, cf);
    if (!text) return;
    Problem problem;
    std::vector<std::string> params;
    for (const Action::Param& x : a.params) params.push_back(x.name);
    Expected<Condition> c = parse_condition(*text, model, &problem, params);
    if (c) {
      if (auto unbound = bind_params(*c, a)) {
        problem = *unbound;
        c = Error{problem.message};
      }
    }
    if (!c) {
      condition_problem(r, *node, cf, *text, problem);
      return;
    }
    (std::string(which) == "pre" ? a.pre : a.post) = std::move(*c);
  }
  out.push_back(std::move(a));
}

void read_watch(TomlReader& r, const toml::table& t, std::string_view field, const CellModel& model,
                std::vector<Watch>& out, std::set<std::string>& names) {
  r.check_keys(t, field, {"name", "condition"});
  Watch w;
  w.line = config::line_of(t);
  std::optional<std::string> n = read_name(r, t, field, "watch", "tower_built", names);
  if (!n) return;
  w.name = std::move(*n);
  const std::string cf = "watch." + w.name + ".condition";
  const toml::node* node = r.required(t, field, "condition", "the condition to watch");
  if (node == nullptr) return;
  const std::optional<std::string> text = r.string(*node, cf);
  if (!text) return;
  Problem problem;
  Expected<Condition> c = parse_condition(*text, model, &problem);
  if (!c) {
    condition_problem(r, *node, cf, *text, problem);
    return;
  }
  w.condition = std::move(*c);
  out.push_back(std::move(w));
}

template <typename Read, typename Item>
void read_list(TomlReader& r, const toml::table& doc, const char* key, const CellModel& model, Read read,
               std::vector<Item>& out) {
  const toml::node* node = doc.get(key);
  if (node == nullptr) return;
  const toml::array* list = r.tables(*node, key);
  if (list == nullptr) return;
  std::set<std::string> names;
  for (std::size_t i = 0; i < list->size(); ++i) {
    read(r, *list->get(i)->as_table(), config::index_of(key, i), model, out, names);
  }
}

}  // namespace

const Action* CellConditions::find_action(std::string_view name) const {
  const auto a = std::find_if(actions.begin(), actions.end(), [&](const Action& x) { return x.name == name; });
  return a == actions.end() ? nullptr : &*a;
}

Expected<CellConditions> load_conditions(const std::filesystem::path& file, const CellModel& model) {
  const Expected<std::string> text = config::read_toml_file(file, "an actions file");
  if (!text) return text.error();
  return parse_conditions(*text, file, model);
}

Expected<CellConditions> parse_conditions(std::string_view text, const std::filesystem::path& source,
                                          const CellModel& model) {
  TomlReader r(source, config::ErrorPolicy::kCollect);
  CellConditions out;
  out.file = source;
  try {
    const std::optional<toml::table> doc = r.parse(text);
    if (doc) {
      r.check_keys(*doc, "", {"action", "watch"});
      read_list(r, *doc, "action", model, read_action, out.actions);
      read_list(r, *doc, "watch", model, read_watch, out.watches);
    }
  } catch (const config::ReadError&) {
    // A fail() stopped the reading; the message has it.
  }
  if (r.failed()) return Error{r.message()};
  return out;
}

Expected<CellConditions> load_cell_conditions(const CellModel& model) {
  const std::filesystem::path& file = model.config().actions_file;
  if (file.empty()) return CellConditions{};
  return load_conditions(file, model);
}

Expected<std::vector<Action>> load_actions(const std::filesystem::path& file, const CellModel& model) {
  Expected<CellConditions> all = load_conditions(file, model);
  if (!all) return all.error();
  return std::move(all->actions);
}

std::string signature(const Action& action) {
  std::string out = action.name + "(";
  for (std::size_t i = 0; i < action.params.size(); ++i) {
    const Action::Param& p = action.params[i];
    out += (i > 0 ? ", ?" : "?") + p.name + (p.type ? ":" + p.type_name : "");
  }
  return out + ")";
}

Expected<Ok> check_arguments(const Action& action, std::span<const std::string> args) {
  if (args.size() > action.params.size()) {
    return Error{action.name + " takes at most " + std::to_string(action.params.size()) + " argument" +
                 (action.params.size() == 1 ? "" : "s") + ", " + signature(action) + ", not " +
                 std::to_string(args.size())};
  }
  for (const std::string& arg : args) {
    // An id, as the poses name objects: no condition text, no variable.
    if (arg.empty() || arg.size() > kMaxIdLength || !printable_utf8(arg) || arg.front() == '?' ||
        arg.find_first_of("(), \t") != std::string::npos) {
      return Error{action.name + ": '" + arg + "' is not an object id (a condition is asked alone, not as an argument)"};
    }
  }
  return Ok{};
}

Expected<Answer> check_action(const Action& action, bool post, std::span<const std::string> args, const Graph& graph,
                              std::size_t max_bindings) {
  if (Expected<Ok> fit = check_arguments(action, args); !fit) return fit.error();
  std::map<std::string, std::string> given;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const Action::Param& p = action.params[i];
    if (p.type) {
      if (const auto o = graph.find(args[i]); o && graph.type(*o) != *p.type) {
        return Error{action.name + ": ?" + p.name + " is a " + p.type_name + ", and " + args[i] + " is a " +
                     graph.model().types()[graph.type(*o).value()].name};
      }
    }
    given.emplace(p.name, args[i]);
  }
  return evaluate(post ? action.post : action.pre, graph, given, max_bindings);
}

}  // namespace sg::cond
