#include "sg/demonstration/learn.hpp"

#include <algorithm>
#include <numeric>
#include <optional>
#include <set>

namespace sg::demo {
namespace {

using Mapping = std::map<std::string, std::string>;  // id -> variable

std::string variable(std::size_t k) {
  static const char* kNames[] = {"x", "y", "z", "w", "u", "v"};
  return k < std::size(kNames) ? kNames[k] : "o" + std::to_string(k + 1);
}

std::optional<LiftedAtom> lift(const NamedTriplet& t, const Mapping& m) {
  const auto s = m.find(t.subject), o = m.find(t.object);
  if (s == m.end() || o == m.end()) return std::nullopt;
  return LiftedAtom{t.relation, s->second, o->second};
}

std::set<LiftedAtom> lift_all(const auto& triplets, const Mapping& m) {
  std::set<LiftedAtom> out;
  for (const NamedTriplet& t : triplets) {
    if (auto a = lift(t, m)) out.insert(*a);
  }
  return out;
}

// An example under one mapping of its objects to variables.
struct Lifted {
  Mapping mapping;
  std::set<LiftedAtom> add, del, before;
  bool gripper_free = false;
};

// held -> x, then `others` in this order, the gripper -> g.
Lifted lifted(const Example& e, const std::vector<std::string>& others, const std::string& holding) {
  Lifted l;
  std::size_t k = 0;
  if (!e.action.held.empty()) l.mapping[e.action.held] = variable(k++);
  for (const std::string& o : others) l.mapping[o] = variable(k++);
  if (!e.action.gripper.empty()) l.mapping[e.action.gripper] = "g";
  l.add = lift_all(e.action.added, l.mapping);
  l.del = lift_all(e.action.deleted, l.mapping);
  l.before = lift_all(e.action.before, l.mapping);
  l.gripper_free = !e.action.gripper.empty() &&
                   std::none_of(e.action.before.begin(), e.action.before.end(), [&](const NamedTriplet& t) {
                     return t.relation == holding && t.subject == e.action.gripper;
                   });
  return l;
}

std::vector<std::string> others_of(const Action& a) {
  std::vector<std::string> out;
  for (const std::string& o : a.objects) {
    if (o != a.held) out.push_back(o);
  }
  return out;  // sorted, as Action::objects
}

struct Group {
  std::vector<const Example*> examples;
  std::vector<Lifted> lifted;  // per example, under the mapping that unifies it with the first
};

// The plain name of what the effects do to the held object ?x.
std::string plain_name(const Operator& op, const std::string& holding) {
  const auto added = [&](const std::string& r, bool pair) {
    return std::any_of(op.add.begin(), op.add.end(), [&](const LiftedAtom& a) {
      return a.relation == r && a.subject == "x" && (pair ? a.object != "x" : a.object == "x");
    });
  };
  const auto deleted = [&](const std::string& r) {
    return std::any_of(op.del.begin(), op.del.end(),
                       [&](const LiftedAtom& a) { return a.relation == r && a.subject == "x" && a.object != "x"; });
  };
  std::vector<std::string> words;
  if (std::any_of(op.add.begin(), op.add.end(), [&](const LiftedAtom& a) { return a.relation == holding; })) {
    words.emplace_back("pick");
  }
  if (deleted("on_top_of") && !added("on_top_of", true)) words.emplace_back("take_off");
  if (added("on_a_side", false)) words.emplace_back("tilt");
  if (added("on_top_of", true)) words.emplace_back("place_on");
  std::string name;
  for (const std::string& w : words) name += (name.empty() ? "" : "_and_") + w;
  return name;
}

}  // namespace

std::string atom_text(const LiftedAtom& a) {
  return a.subject == a.object ? a.relation + "(?" + a.subject + ")"
                               : a.relation + "(?" + a.subject + ", ?" + a.object + ")";
}

std::vector<Operator> learn(std::span<const Example> examples, const LearnOptions& options) {
  std::vector<Group> groups;
  for (const Example& e : examples) {
    std::vector<std::string> others = others_of(e.action);
    bool placed = false;
    for (Group& g : groups) {
      const Action& first = g.examples.front()->action;
      if (others.size() != others_of(first).size() || e.action.held.empty() != first.held.empty() ||
          e.action.gripper.empty() != first.gripper.empty() || others.size() > 6) {
        continue;
      }
      // Every order of the other objects (at most 6! = 720): the first whose
      // lifted effects are the group's.
      std::vector<std::string> order = others;
      std::sort(order.begin(), order.end());
      do {
        Lifted l = lifted(e, order, options.holding);
        if (l.add == g.lifted.front().add && l.del == g.lifted.front().del) {
          g.examples.push_back(&e);
          g.lifted.push_back(std::move(l));
          placed = true;
        }
      } while (!placed && std::next_permutation(order.begin(), order.end()));
      if (placed) break;
    }
    if (!placed) groups.push_back({{&e}, {lifted(e, others, options.holding)}});
  }

  std::vector<Operator> out;
  std::set<std::string> names;
  for (const Group& g : groups) {
    if (g.examples.size() < options.min_examples) continue;
    Operator op;
    const Lifted& first = g.lifted.front();
    op.add.assign(first.add.begin(), first.add.end());
    op.del.assign(first.del.begin(), first.del.end());
    if (op.add.empty() && op.del.empty()) continue;  // nothing done: not an operator
    // Parameters: ?x first, the others, ?g last; a type where all agree.
    std::vector<std::pair<std::string, std::string>> vars;  // variable, id in the first example
    for (const auto& [id, var] : first.mapping) vars.emplace_back(var, id);
    std::sort(vars.begin(), vars.end(), [](const auto& a, const auto& b) {
      const auto rank = [](const std::string& v) { return v == "g" ? 2 : (v == "x" ? 0 : 1); };
      return std::pair(rank(a.first), a.first) < std::pair(rank(b.first), b.first);
    });
    for (const auto& [var, id] : vars) {
      std::optional<std::string> type;
      for (std::size_t i = 0; i < g.examples.size(); ++i) {
        std::string this_id;
        for (const auto& [oid, ov] : g.lifted[i].mapping) {
          if (ov == var) this_id = oid;
        }
        const auto t = g.examples[i]->types.find(this_id);
        const std::string name = t == g.examples[i]->types.end() ? "" : t->second;
        if (!type) {
          type = name;
        } else if (*type != name) {
          type = "";
        }
      }
      op.params.push_back({var, type.value_or("")});
    }
    // Preconditions: what held before in every example; and the effects
    // added were absent before (by definition, in every example).
    std::map<LiftedAtom, std::size_t> support;
    for (const Lifted& l : g.lifted) {
      for (const LiftedAtom& a : l.before) ++support[a];
    }
    for (const auto& [a, n] : support) {
      if (n == g.examples.size()) op.pre.push_back({a, true, n});
    }
    for (const LiftedAtom& a : op.add) op.pre.push_back({a, false, g.examples.size()});
    op.gripper_free_before =
        std::all_of(g.lifted.begin(), g.lifted.end(), [](const Lifted& l) { return l.gripper_free; });
    for (const Example* e : g.examples) op.sources.push_back(e->source);
    const std::string plain = plain_name(op, options.holding);
    const std::string base = plain.empty() ? "action_" + std::to_string(out.size() + 1) : plain;
    op.name = base;
    for (int k = 2; names.count(op.name) != 0; ++k) op.name = base + "_" + std::to_string(k);
    names.insert(op.name);
    out.push_back(std::move(op));
  }
  return out;
}

std::string to_actions_toml(std::span<const Operator> operators) {
  std::string out =
      "# Operators learned by sg learn from demonstrations (docs/DEMONSTRATION.md\n"
      "# \"Learning operators\"), in the actions format of docs/CONDITIONS.md.\n";
  for (const Operator& op : operators) {
    out += "\n# " + std::to_string(op.sources.size()) + (op.sources.size() == 1 ? " example: " : " examples: ");
    for (std::size_t i = 0; i < op.sources.size(); ++i) out += (i == 0 ? "" : "; ") + op.sources[i];
    out += "\n[[action]]\nname = \"" + op.name + "\"\nparams = [";
    for (std::size_t i = 0; i < op.params.size(); ++i) {
      out += (i == 0 ? "\"?" : ", \"?") + op.params[i].variable +
             (op.params[i].type.empty() ? "" : ":" + op.params[i].type) + "\"";
    }
    out += "]\n# pre, each literal with its support (examples in which it was so before):\n#  ";
    std::string pre;
    for (const Operator::Literal& l : op.pre) {
      const std::string text = (l.positive ? "" : "not ") + atom_text(l.atom);
      pre += (pre.empty() ? "" : ", ") + text;
      out += " " + text + " " + std::to_string(l.support) + "/" + std::to_string(op.sources.size()) + ";";
    }
    if (op.gripper_free_before) {
      pre += (pre.empty() ? "" : ", ") + std::string("not holding(?g, _)");
      out += " not holding(?g, _) " + std::to_string(op.sources.size()) + "/" + std::to_string(op.sources.size()) + ";";
    }
    out += "\npre = \"" + pre + "\"\n";
    std::string post;
    for (const LiftedAtom& a : op.add) post += (post.empty() ? "" : ", ") + atom_text(a);
    for (const LiftedAtom& a : op.del) post += (post.empty() ? "" : ", ") + std::string("not ") + atom_text(a);
    out += "post = \"" + post + "\"\n";
  }
  return out;
}

namespace {

std::string pddl_atom(const LiftedAtom& a) {
  return a.subject == a.object ? "(" + a.relation + " ?" + a.subject + ")"
                               : "(" + a.relation + " ?" + a.subject + " ?" + a.object + ")";
}

std::string pddl_fact(const NamedTriplet& t) {
  return t.subject == t.object ? "(" + t.relation + " " + t.subject + ")"
                               : "(" + t.relation + " " + t.subject + " " + t.object + ")";
}

std::string pddl_and(const std::vector<std::string>& parts) {
  if (parts.size() == 1) return parts.front();
  std::string out = "(and";
  for (const std::string& p : parts) out += " " + p;
  return out + ")";
}

}  // namespace

std::string to_pddl_domain(std::span<const Operator> operators, const std::string& domain,
                           const std::map<std::string, std::string>& object_types, std::span<const Graph> states) {
  std::map<std::string, bool> predicates;  // relation -> binary
  std::set<std::string> types;
  for (const auto& [id, type] : object_types) types.insert(type);
  for (const Graph& g : states) {
    for (const NamedTriplet& t : g) predicates[t.relation] = t.subject != t.object;
  }
  for (const Operator& op : operators) {
    for (const Operator::Literal& l : op.pre) predicates[l.atom.relation] = l.atom.subject != l.atom.object;
    for (const auto* list : {&op.add, &op.del}) {
      for (const LiftedAtom& a : *list) predicates[a.relation] = a.subject != a.object;
    }
    for (const Operator::Param& p : op.params) {
      if (!p.type.empty()) types.insert(p.type);
    }
  }
  std::string out = "; Learned by sg learn from demonstrations (docs/DEMONSTRATION.md).\n(define (domain " + domain +
                    ")\n  (:requirements :strips :typing :negative-preconditions)\n";
  if (!types.empty()) {
    out += "  (:types";
    for (const std::string& t : types) out += " " + t;
    out += " - object)\n";
  }
  out += "  (:predicates";
  for (const auto& [r, binary] : predicates) out += binary ? " (" + r + " ?a ?b)" : " (" + r + " ?a)";
  out += ")\n";
  for (const Operator& op : operators) {
    out += "  (:action " + op.name + "\n    :parameters (";
    for (std::size_t i = 0; i < op.params.size(); ++i) {
      out += (i == 0 ? "?" : " ?") + op.params[i].variable + " - " +
             (op.params[i].type.empty() ? "object" : op.params[i].type);
    }
    out += ")\n";
    std::vector<std::string> pre;
    for (const Operator::Literal& l : op.pre) pre.push_back(l.positive ? pddl_atom(l.atom) : "(not " + pddl_atom(l.atom) + ")");
    if (op.gripper_free_before) out += "    ; and not holding(?g, _), which is not STRIPS\n";
    if (!pre.empty()) out += "    :precondition " + pddl_and(pre) + "\n";
    std::vector<std::string> effect;
    for (const LiftedAtom& a : op.add) effect.push_back(pddl_atom(a));
    for (const LiftedAtom& a : op.del) effect.push_back("(not " + pddl_atom(a) + ")");
    out += "    :effect " + pddl_and(effect) + ")\n";
  }
  return out + ")\n";
}

std::string to_pddl_problem(const std::string& domain, const std::string& problem, const Graph& initial,
                            const Graph& goal, const std::map<std::string, std::string>& types) {
  std::set<std::string> objects;
  for (const Graph* g : {&initial, &goal}) {
    for (const NamedTriplet& t : *g) {
      objects.insert(t.subject);
      objects.insert(t.object);
    }
  }
  std::string out = "; The demonstration's initial and final states (sg learn).\n(define (problem " + problem +
                    ")\n  (:domain " + domain + ")\n  (:objects";
  for (const std::string& o : objects) {
    const auto t = types.find(o);
    out += " " + o + " - " + (t == types.end() ? "object" : t->second);
  }
  out += ")\n  (:init";
  for (const NamedTriplet& t : initial) out += " " + pddl_fact(t);
  out += ")\n  (:goal (and";
  for (const NamedTriplet& t : goal) out += " " + pddl_fact(t);
  return out + ")))\n";
}

}  // namespace sg::demo
