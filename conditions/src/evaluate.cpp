#include "sg/conditions/evaluate.hpp"

#include <algorithm>
#include <functional>
#include <set>

#include "sg/explain.hpp"
#include "sg/suggest.hpp"

namespace sg::cond {

namespace {

class Enumerator {
 public:
  Enumerator(const Condition& c, const Graph& g) : c_(c), g_(g), value_(c.variables.size()) {}

  bool eval(std::uint32_t node) {
    const Node& n = c_.nodes[node];
    switch (n.kind) {
      case Node::Kind::kAtom: return atom(n);
      case Node::Kind::kNot: return !eval(n.children[0]);
      case Node::Kind::kAnd:
        for (const std::uint32_t ch : n.children) {
          if (!eval(ch)) return false;
        }
        return true;
      case Node::Kind::kOr:
        for (const std::uint32_t ch : n.children) {
          if (eval(ch)) return true;
        }
        return false;
      case Node::Kind::kExists:
      case Node::Kind::kForall: {
        const bool exists = n.kind == Node::Kind::kExists;
        bool result = !exists;
        enumerate(n.bound, 0, [&] {
          const bool body = eval(n.children[0]);
          if (body == exists) {
            result = exists;
            return false;  // decided: stop
          }
          return true;
        });
        return result;
      }
    }
    return false;
  }

  // Every assignment of `vars` (from index `k`) over the objects of their
  // types; `visit` returns false to stop. Returns false if stopped.
  bool enumerate(const std::vector<std::uint32_t>& vars, std::size_t k, const std::function<bool()>& visit) {
    if (k == vars.size()) return visit();
    const Variable& v = c_.variables[vars[k]];
    for (std::uint32_t o = 0; o < g_.slot_count(); ++o) {
      if (!g_.live(o) || (v.type && g_.type(o) != *v.type)) continue;
      value_[vars[k]] = o;
      const bool go_on = enumerate(vars, k + 1, visit);
      value_[vars[k]].reset();
      if (!go_on) return false;
    }
    return true;
  }

  std::string render(std::uint32_t node) const {
    const Node& n = c_.nodes[node];
    switch (n.kind) {
      case Node::Kind::kAtom: {
        std::string out = n.relation + "(";
        for (std::size_t i = 0; i < n.args.size(); ++i) {
          const Term& t = n.args[i];
          out += i == 0 ? "" : ", ";
          if (t.kind == Term::Kind::kVariable && value_[t.variable]) {
            out += g_.id(*value_[t.variable]);
          } else if (t.kind == Term::Kind::kVariable && !named_[t.variable].empty()) {
            out += named_[t.variable];  // given an id the graph does not hold
          } else {
            out += t.kind == Term::Kind::kVariable ? "?" + t.name : t.name;
          }
        }
        return out + ")";
      }
      case Node::Kind::kNot: return "not " + render(n.children[0]);
      case Node::Kind::kAnd:
      case Node::Kind::kOr: {
        std::string out = "(";
        for (std::size_t i = 0; i < n.children.size(); ++i) {
          out += (i == 0 ? "" : n.kind == Node::Kind::kAnd ? ", " : " or ") + render(n.children[i]);
        }
        return out + ")";
      }
      case Node::Kind::kExists:
      case Node::Kind::kForall: {
        std::string out = n.kind == Node::Kind::kExists ? "exists" : "forall";
        for (const std::uint32_t v : n.bound) {
          out += " ?" + c_.variables[v].name;
          if (!c_.variables[v].type_name.empty()) out += ":" + c_.variables[v].type_name;
        }
        return out + " (" + render(n.children[0]) + ")";
      }
    }
    return "";
  }

  std::vector<std::optional<std::uint32_t>>& values() { return value_; }
  // A variable given an id the graph does not hold: shown by that id.
  void name(std::uint32_t variable, std::string id) { named_[variable] = std::move(id); }

  // The atom at `node` with every argument an object of the graph, as the
  // variables stand: a reason can be asked of its plugin.
  std::optional<Answer::Reason> ground(std::uint32_t node) const {
    const Node& n = c_.nodes[node];
    if (n.kind != Node::Kind::kAtom) return std::nullopt;
    std::string ids[2];
    for (std::size_t i = 0; i < n.args.size(); ++i) {
      const Term& t = n.args[i];
      if (t.kind == Term::Kind::kWildcard) return std::nullopt;
      if (t.kind == Term::Kind::kVariable) {
        if (!value_[t.variable]) return std::nullopt;
        ids[i] = g_.id(*value_[t.variable]);
      } else {
        if (!g_.find(t.name)) return std::nullopt;
        ids[i] = t.name;
      }
    }
    Answer::Reason r;
    r.atom = render(node);
    r.relation = n.relation_id;
    r.subject = ids[0];
    r.object = n.args.size() == 1 ? ids[0] : ids[1];
    return r;
  }

 private:
  bool atom(const Node& n) {
    std::optional<std::uint32_t> arg[2];
    for (std::size_t i = 0; i < n.args.size(); ++i) {
      const Term& t = n.args[i];
      if (t.kind == Term::Kind::kWildcard) continue;
      if (t.kind == Term::Kind::kVariable) {
        if (!value_[t.variable]) return false;  // a variable with nothing to range over
        arg[i] = value_[t.variable];
      } else {
        arg[i] = g_.find(t.name);
        if (!arg[i]) return false;  // not in the cell: does not hold (and is warned of)
      }
    }
    if (n.args.size() == 1) {  // an attribute is the triplet (x, a, x)
      if (!arg[0]) return g_.any(n.relation_id, std::nullopt, std::nullopt);
      return g_.holds(n.relation_id, *arg[0], *arg[0]);
    }
    return g_.any(n.relation_id, arg[0], arg[1]);
  }

  const Condition& c_;
  const Graph& g_;
  std::vector<std::optional<std::uint32_t>> value_;
  std::vector<std::string> named_ = std::vector<std::string>(c_.variables.size());
};

// The condition's top-level literals: the parts of a conjunction, or itself.
std::vector<std::uint32_t> literals_of(const Condition& c) {
  const Node& root = c.nodes[c.root];
  if (root.kind == Node::Kind::kAnd) return root.children;
  return {c.root};
}

}  // namespace

Answer evaluate(const Condition& c, const Graph& g, std::size_t max_bindings) { return evaluate(c, g, {}, max_bindings); }

Answer evaluate(const Condition& c, const Graph& g, const std::map<std::string, std::string>& given,
                std::size_t max_bindings) {
  Answer a;
  // Ids the condition names that the graph does not hold.
  std::vector<std::string_view> ids;
  for (std::uint32_t o = 0; o < g.slot_count(); ++o) {
    if (g.live(o)) ids.emplace_back(g.id(o));
  }
  std::set<std::string> warned;
  for (const Node& n : c.nodes) {
    for (const Term& t : n.args) {
      if (t.kind == Term::Kind::kObject && !g.find(t.name) && warned.insert(t.name).second) {
        a.warnings.push_back(t.name + " is not in the cell" + did_you_mean(t.name, ids));
      }
    }
  }

  Enumerator e(c, g);
  std::vector<std::uint32_t> free;
  for (const std::uint32_t v : c.free_variables()) {
    const auto it = given.find(c.variables[v].name);
    if (it == given.end()) {
      free.push_back(v);
      continue;
    }
    e.values()[v] = g.find(it->second);
    if (!e.values()[v]) {
      e.name(v, it->second);
      if (warned.insert(it->second).second) {
        a.warnings.push_back(it->second + " is not in the cell" + did_you_mean(it->second, ids));
      }
    }
  }
  for (const std::uint32_t v : free) a.variables.push_back(c.variables[v].name);
  const std::vector<std::uint32_t> literals = literals_of(c);
  std::size_t best = 0;
  bool have_best = false;
  std::vector<std::optional<std::uint32_t>> nearest(c.variables.size());
  e.enumerate(free, 0, [&] {
    if (e.eval(c.root)) {
      a.holds = true;
      ++a.binding_count;
      if (a.bindings.size() < max_bindings) {
        std::vector<std::string> b;
        b.reserve(free.size());
        for (const std::uint32_t v : free) b.emplace_back(g.id(*e.values()[v]));
        a.bindings.push_back(std::move(b));
      }
    } else if (!a.holds) {
      std::size_t met = 0;
      for (const std::uint32_t l : literals) met += e.eval(l) ? 1 : 0;
      if (!have_best || met > best) {
        best = met;
        have_best = true;
        nearest = e.values();
      }
    }
    return true;
  });
  if (a.holds) return a;
  // Why not: the literals under the nearest binding (or as they stand).
  for (std::size_t v = 0; v < nearest.size(); ++v) {
    if (std::find(free.begin(), free.end(), v) != free.end()) e.values()[v] = nearest[v];
  }
  for (const std::uint32_t v : free) {
    if (nearest[v]) a.nearest.emplace_back(g.id(*nearest[v]));
  }
  for (const std::uint32_t l : literals) {
    const bool holds = e.eval(l);
    const std::string text = e.render(l);
    a.literals.push_back({text, holds});
    if (holds) continue;
    if (c.nodes[l].kind == Node::Kind::kNot) {
      const std::uint32_t atom = c.nodes[l].children[0];
      a.present.push_back(e.render(atom));  // what must not be, is
      if (auto r = e.ground(atom)) {
        r->must_hold = false;
        a.reasons.push_back(std::move(*r));
      }
    } else {
      a.missing.push_back(text);
      if (auto r = e.ground(l)) a.reasons.push_back(std::move(*r));
    }
  }
  return a;
}

namespace {

// Whether the cell's tables admit `r` on these objects at all.
bool admitted(const CellModel& model, RelationId r, TypeId subject, TypeId object, bool attribute) {
  const auto has = [r](std::span<const RelationId> list) { return std::find(list.begin(), list.end(), r) != list.end(); };
  return attribute ? has(model.attributes_of(subject)) || has(model.derived_of(subject))
                   : has(model.predicates_of(subject, object));
}

}  // namespace

std::optional<std::string> unadmitted(const CellModel& model, const Answer::Reason& r, TypeId st, TypeId ot) {
  const bool attribute = r.object == r.subject;
  if (admitted(model, r.relation, st, ot, attribute)) return std::nullopt;
  return "the cell's tables do not admit " + model.relations()[r.relation.value()].name + " for " +
         (attribute ? "a " + model.types()[st.value()].name
                    : "a " + model.types()[st.value()].name + " and a " + model.types()[ot.value()].name);
}

std::string reason_text(const Answer::Reason& r, const Measured& m) {
  std::string why = to_text(m.raw, m.mode);
  // The test already decides the way the condition wants; the graph
  // follows once it has decided so for the dwell (docs/SEMANTICS.md "Dwell").
  if (m.holds == r.must_hold) {
    why += std::string(why.empty() ? "" : "; ") + "the test decides so now: the graph follows after its dwell";
  }
  return why;
}

void add_reasons(Answer& answer, const SceneState& state) {
  for (Answer::Reason& r : answer.reasons) {
    const std::optional<ObjectIndex> s = state.find_object(r.subject);
    const std::optional<ObjectIndex> o = state.find_object(r.object);
    if (!s || !o) continue;
    const bool attribute = r.object == r.subject;
    if (auto no = unadmitted(state.model(), r, state.object(*s).type, state.object(*o).type)) {
      r.why = std::move(*no);
      continue;
    }
    Measured m;
    if (!measure(state, r.relation, *s, attribute ? std::nullopt : std::optional<ObjectIndex>(*o), m)) continue;
    r.why = reason_text(r, m);
  }
}

std::string explain(const Answer& a) {
  std::string out;
  if (a.holds) {
    out = "holds";
    if (!a.variables.empty()) {
      out += ", " + std::to_string(a.binding_count) + (a.binding_count == 1 ? " binding" : " bindings");
      for (const auto& b : a.bindings) {
        out += "\n  ";
        for (std::size_t i = 0; i < b.size(); ++i) out += (i == 0 ? "?" : ", ?") + a.variables[i] + " = " + b[i];
      }
    }
  } else {
    out = "does not hold";
    if (!a.nearest.empty()) {
      out += "; nearest:";
      for (std::size_t i = 0; i < a.nearest.size(); ++i) out += (i == 0 ? " ?" : ", ?") + a.variables[i] + " = " + a.nearest[i];
    }
    auto why = [&](const std::string& atom, bool must_hold) {
      for (const Answer::Reason& r : a.reasons) {
        if (r.must_hold == must_hold && r.atom == atom && !r.why.empty()) return " — " + r.why;
      }
      return std::string();
    };
    for (const std::string& m : a.missing) out += "\n  missing: " + m + why(m, true);
    for (const std::string& p : a.present) out += "\n  present, must not be: " + p + why(p, false);
  }
  for (const std::string& w : a.warnings) out += "\n  warning: " + w;
  return out;
}

}  // namespace sg::cond
