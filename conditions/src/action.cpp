#include "sg/conditions/action.hpp"

#include <algorithm>
#include <cctype>
#include <set>

#include "sg/config/toml_reader.hpp"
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

void read_action(TomlReader& r, const toml::table& t, std::string_view field, const CellModel& model,
                 std::vector<Action>& out, std::set<std::string>& names) {
  r.check_keys(t, field, {"name", "params", "pre", "post"});
  Action a;
  a.line = config::line_of(t);
  const toml::node* name = r.required(t, field, "name", "the action's name, as name = \"stack\"");
  if (name == nullptr) return;
  const std::optional<std::string> n = r.string(*name, config::field_of(field, "name"));
  if (!n) return;
  if (!plain_name(*n)) {
    r.error(*name, config::field_of(field, "name"), "'" + *n + "' is not a plain name (letters, digits, '_')");
    return;
  }
  if (!names.insert(*n).second) {
    r.error(*name, config::field_of(field, "name"), "a second action named '" + *n + "'");
    return;
  }
  a.name = *n;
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

}  // namespace

Expected<std::vector<Action>> load_actions(const std::filesystem::path& file, const CellModel& model) {
  const Expected<std::string> text = config::read_toml_file(file, "an actions file");
  if (!text) return text.error();
  TomlReader r(file, config::ErrorPolicy::kCollect);
  std::vector<Action> out;
  try {
    const std::optional<toml::table> doc = r.parse(*text);
    if (doc) {
      r.check_keys(*doc, "", {"action"});
      if (const toml::node* actions = doc->get("action")) {
        if (const toml::array* list = r.tables(*actions, "action")) {
          std::set<std::string> names;
          for (std::size_t i = 0; i < list->size(); ++i) {
            read_action(r, *list->get(i)->as_table(), config::index_of("action", i), model, out, names);
          }
        }
      }
    }
  } catch (const config::ReadError&) {
    // A fail() stopped the reading; the message has it.
  }
  if (r.failed()) return Error{r.message()};
  return out;
}

Expected<Answer> check_action(const Action& action, bool post, std::span<const std::string> args, const Graph& graph) {
  if (args.size() != action.params.size()) {
    return Error{action.name + " takes " + std::to_string(action.params.size()) + " argument" +
                 (action.params.size() == 1 ? "" : "s") + ", not " + std::to_string(args.size())};
  }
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
  return evaluate(post ? action.post : action.pre, graph, given);
}

}  // namespace sg::cond
