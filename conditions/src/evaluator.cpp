#include "sg/conditions/evaluator.hpp"

#include <algorithm>
#include <bit>

namespace sg::cond {
namespace {

constexpr std::uint32_t kUnbound = Graph::kNone;
constexpr std::uint32_t kWild = Graph::kNone - 2;

constexpr std::uint64_t bit(std::uint32_t v) noexcept { return std::uint64_t{1} << v; }

}  // namespace

Expected<Evaluator> Evaluator::compile(const Condition& c) {
  if (c.variables.size() > kMaxVariables) {
    return Error{"the condition has " + std::to_string(c.variables.size()) + " variables; at most " +
                 std::to_string(kMaxVariables) + " are evaluated"};
  }
  Evaluator e;
  e.value_.assign(c.variables.size(), kUnbound);
  for (std::uint32_t v = 0; v < c.variables.size(); ++v) {
    e.type_.push_back(c.variables[v].type);
    if (!c.variables[v].quantified) e.free_ |= bit(v);
  }
  e.scopes_.emplace_back();  // the free variables' scope, filled once its body is built
  if (!c.nodes.empty()) {
    const std::uint32_t root = e.build(c, c.root, false);
    std::vector<std::uint32_t> conjuncts;
    e.flatten(root, conjuncts);
    e.scopes_[0] = Scope{e.free_, static_cast<std::uint32_t>(e.conj_.size()), static_cast<std::uint32_t>(conjuncts.size())};
    e.conj_.insert(e.conj_.end(), conjuncts.begin(), conjuncts.end());
  }
  e.resolved_.assign(e.constants_.size(), kMissing);
  return e;
}

std::uint32_t Evaluator::build(const Condition& c, std::uint32_t node, bool negated) {
  const Node& n = c.nodes[node];
  const auto push = [this](CNode x) {
    nodes_.push_back(x);
    return static_cast<std::uint32_t>(nodes_.size() - 1);
  };
  const auto negate = [&](std::uint32_t child) {
    CNode x;
    x.kind = Kind::kNot;
    x.first = static_cast<std::uint32_t>(kids_.size());
    x.count = 1;
    x.mask = nodes_[child].mask;
    kids_.push_back(child);
    return push(x);
  };
  switch (n.kind) {
    case Node::Kind::kAtom: {
      CNode x;
      x.kind = Kind::kAtom;
      x.relation = n.relation_id;
      x.arity = static_cast<std::uint8_t>(std::min<std::size_t>(n.args.size(), 2));
      for (std::size_t i = 0; i < x.arity; ++i) {
        const Term& t = n.args[i];
        if (t.kind == Term::Kind::kObject) {
          const auto known = std::find(constants_.begin(), constants_.end(), t.name);
          x.arg[i] = {Arg::Kind::kObject, static_cast<std::uint32_t>(known - constants_.begin())};
          if (known == constants_.end()) constants_.push_back(t.name);
        } else if (t.kind == Term::Kind::kVariable) {
          x.arg[i] = {Arg::Kind::kVariable, t.variable};
          x.mask |= bit(t.variable);
        } else {
          x.arg[i] = {Arg::Kind::kAny, 0};
        }
      }
      const std::uint32_t atom = push(x);
      return negated ? negate(atom) : atom;
    }
    case Node::Kind::kNot: return build(c, n.children[0], !negated);
    case Node::Kind::kAnd:
    case Node::Kind::kOr: {
      std::vector<std::uint32_t> kids;
      for (const std::uint32_t ch : n.children) kids.push_back(build(c, ch, negated));
      CNode x;
      x.kind = (n.kind == Node::Kind::kAnd) != negated ? Kind::kAnd : Kind::kOr;
      x.first = static_cast<std::uint32_t>(kids_.size());
      x.count = static_cast<std::uint32_t>(kids.size());
      for (const std::uint32_t k : kids) x.mask |= nodes_[k].mask;
      kids_.insert(kids_.end(), kids.begin(), kids.end());
      return push(x);
    }
    case Node::Kind::kExists:
    case Node::Kind::kForall: {
      // forall V (B) is not exists V (not B).
      const bool forall = n.kind == Node::Kind::kForall;
      const std::uint32_t body = build(c, n.children[0], forall);
      std::uint64_t vars = 0;
      for (const std::uint32_t v : n.bound) vars |= bit(v);
      CNode x;
      x.kind = Kind::kExists;
      x.first = add_scope(vars, body);
      x.mask = nodes_[body].mask | vars;
      const std::uint32_t exists = push(x);
      return negated != forall ? negate(exists) : exists;
    }
  }
  return push(CNode{});
}

std::uint32_t Evaluator::add_scope(std::uint64_t vars, std::uint32_t body) {
  std::vector<std::uint32_t> conjuncts;
  flatten(body, conjuncts);
  scopes_.push_back(Scope{vars, static_cast<std::uint32_t>(conj_.size()), static_cast<std::uint32_t>(conjuncts.size())});
  conj_.insert(conj_.end(), conjuncts.begin(), conjuncts.end());
  return static_cast<std::uint32_t>(scopes_.size() - 1);
}

void Evaluator::flatten(std::uint32_t node, std::vector<std::uint32_t>& out) const {
  const CNode& n = nodes_[node];
  if (n.kind != Kind::kAnd) {
    out.push_back(node);
    return;
  }
  for (std::uint32_t k = 0; k < n.count; ++k) flatten(kids_[n.first + k], out);
}

void Evaluator::give(std::uint32_t variable, std::uint32_t object) noexcept {
  if (variable >= value_.size() || (free_ & bit(variable)) == 0) return;
  value_[variable] = object;
  given_ |= bit(variable);
}

void Evaluator::forget() noexcept {
  for (std::uint64_t g = given_; g != 0; g &= g - 1) value_[static_cast<std::uint32_t>(std::countr_zero(g))] = kUnbound;
  given_ = 0;
}

void Evaluator::resolve(const Graph& g) noexcept {
  if (g.objects_version() == resolved_version_) return;
  for (std::size_t i = 0; i < constants_.size(); ++i) resolved_[i] = g.find(constants_[i]).value_or(kMissing);
  resolved_version_ = g.objects_version();
}

std::uint64_t Evaluator::count(const Graph& graph, std::uint64_t limit) noexcept {
  if (limit == 0 || scopes_[0].count == 0) return 0;
  g_ = &graph;
  resolve(graph);
  return solve_scope(scopes_[0], free_ & ~given_, limit);
}

std::uint32_t Evaluator::value(const Arg& a) const noexcept {
  switch (a.kind) {
    case Arg::Kind::kObject: return resolved_[a.index];
    case Arg::Kind::kVariable: return value_[a.index];
    case Arg::Kind::kAny: return kWild;
  }
  return kMissing;
}

bool Evaluator::type_ok(std::uint32_t variable, std::uint32_t object) const noexcept {
  return !type_[variable] || g_->type(object) == *type_[variable];
}

bool Evaluator::eval(std::uint32_t node) noexcept {
  const CNode& n = nodes_[node];
  switch (n.kind) {
    case Kind::kAtom: {
      const Graph& g = *g_;
      const std::uint32_t s = value(n.arg[0]);
      if (s == kMissing || s == kUnbound) return false;
      if (n.arity == 1) return s == kWild ? g.count(n.relation) != 0 : g.holds(n.relation, s, s);
      const std::uint32_t o = value(n.arg[1]);
      if (o == kMissing || o == kUnbound) return false;
      if (s == kWild) return o == kWild ? g.count(n.relation) != 0 : g.count_to(n.relation, o) != 0;
      if (o == kWild) return g.count_from(n.relation, s) != 0;
      return g.holds(n.relation, s, o);
    }
    case Kind::kNot: return !eval(kids_[n.first]);
    case Kind::kAnd:
      for (std::uint32_t k = 0; k < n.count; ++k) {
        if (!eval(kids_[n.first + k])) return false;
      }
      return true;
    case Kind::kOr:
      for (std::uint32_t k = 0; k < n.count; ++k) {
        if (eval(kids_[n.first + k])) return true;
      }
      return false;
    case Kind::kExists: {
      const Scope& s = scopes_[n.first];
      return solve_scope(s, s.vars, 1) != 0;
    }
  }
  return false;
}

bool Evaluator::check(const Scope& s, std::uint64_t vars, std::uint64_t before, std::uint64_t after,
                      std::uint32_t skip) noexcept {
  for (std::uint32_t k = 0; k < s.count; ++k) {
    const std::uint32_t c = conj_[s.first + k];
    const std::uint64_t m = nodes_[c].mask & vars;
    if (c != skip && (m & before) != 0 && (m & after) == 0 && !eval(c)) return false;
  }
  return true;
}

std::uint64_t Evaluator::solve_scope(const Scope& s, std::uint64_t vars, std::uint64_t limit) noexcept {
  for (std::uint32_t k = 0; k < s.count; ++k) {
    const std::uint32_t c = conj_[s.first + k];
    if ((nodes_[c].mask & vars) == 0 && !eval(c)) return 0;
  }
  return solve(s, vars, vars, limit);
}

std::uint64_t Evaluator::solve(const Scope& s, std::uint64_t vars, std::uint64_t todo, std::uint64_t limit) noexcept {
  if (todo == 0) return 1;
  const Graph& g = *g_;
  // The positive atom with an unbound variable and the fewest candidates.
  std::uint32_t best = Graph::kNone;
  std::uint32_t best_cost = UINT32_MAX;
  for (std::uint32_t k = 0; k < s.count; ++k) {
    const std::uint32_t c = conj_[s.first + k];
    const CNode& n = nodes_[c];
    if (n.kind != Kind::kAtom || (n.mask & todo) == 0) continue;
    std::uint32_t cost = g.count(n.relation);
    if (n.arity == 2) {
      const bool known0 = n.arg[0].kind == Arg::Kind::kObject ||
                          (n.arg[0].kind == Arg::Kind::kVariable && (todo & bit(n.arg[0].index)) == 0);
      const bool known1 = n.arg[1].kind == Arg::Kind::kObject ||
                          (n.arg[1].kind == Arg::Kind::kVariable && (todo & bit(n.arg[1].index)) == 0);
      if (known0) {
        const std::uint32_t x = value(n.arg[0]);
        cost = x == kMissing ? 0 : g.count_from(n.relation, x);
      } else if (known1) {
        const std::uint32_t x = value(n.arg[1]);
        cost = x == kMissing ? 0 : g.count_to(n.relation, x);
      }
    }
    if (cost == 0) return 0;  // a positive literal nothing can satisfy
    if (cost < best_cost) {
      best = c;
      best_cost = cost;
    }
  }
  std::uint64_t found = 0;
  if (best == Graph::kNone) {  // no atom constrains what is left: the objects of its type
    const auto v = static_cast<std::uint32_t>(std::countr_zero(todo));
    const std::uint64_t rest = todo & ~bit(v);
    for (const std::uint32_t o : type_[v] ? g.objects_of(*type_[v]) : g.objects()) {
      value_[v] = o;
      if (check(s, vars, todo, rest, Graph::kNone)) found += solve(s, vars, rest, limit - found);
      if (found >= limit) break;
    }
    value_[v] = kUnbound;
    return found;
  }
  const CNode& n = nodes_[best];
  // Binds the atom's unbound variables to the triplet (sub, obj), if it
  // fits them (their types; ?x twice: one object), and goes on.
  const auto visit = [&](std::uint32_t sub, std::uint32_t obj) {
    std::uint64_t newly = 0;
    bool fits = true;
    for (std::uint32_t i = 0; i < n.arity && fits; ++i) {
      const Arg& a = n.arg[i];
      if (a.kind != Arg::Kind::kVariable || (todo & bit(a.index)) == 0) continue;
      const std::uint32_t x = i == 0 ? sub : obj;
      if ((newly & bit(a.index)) != 0) {
        fits = value_[a.index] == x;
      } else if (type_ok(a.index, x)) {
        value_[a.index] = x;
        newly |= bit(a.index);
      } else {
        fits = false;
      }
    }
    if (fits) {
      const std::uint64_t rest = todo & ~newly;
      if (check(s, vars, todo, rest, best)) found += solve(s, vars, rest, limit - found);
    }
    for (std::uint64_t b = newly; b != 0; b &= b - 1) value_[static_cast<std::uint32_t>(std::countr_zero(b))] = kUnbound;
  };
  using Fact = Graph::Fact;
  const RelationId r = n.relation;
  const auto walk = [&](std::uint32_t head, std::uint32_t Fact::*next, auto accept) {
    for (std::uint32_t f = head; f != Graph::kNone && found < limit; f = g.facts_[f].*next) {
      const Fact& x = g.facts_[f];
      if (accept(x)) visit(x.subject, x.object);
    }
  };
  const auto all = [](const Fact&) { return true; };
  if (n.arity == 1) {
    walk(g.rel_head_[r.value()], &Fact::rel_next, [](const Fact& x) { return x.subject == x.object; });
    return found;
  }
  const Arg& a0 = n.arg[0];
  const Arg& a1 = n.arg[1];
  const bool open0 = a0.kind == Arg::Kind::kVariable && (todo & bit(a0.index)) != 0;
  const bool open1 = a1.kind == Arg::Kind::kVariable && (todo & bit(a1.index)) != 0;
  if (!open0 && a0.kind != Arg::Kind::kAny) {
    walk(g.out_head_[g.cell(r, value(a0))], &Fact::out_next, all);
  } else if (!open1 && a1.kind != Arg::Kind::kAny) {
    walk(g.in_head_[g.cell(r, value(a1))], &Fact::in_next, all);
  } else if (open0 && open1) {
    walk(g.rel_head_[r.value()], &Fact::rel_next, all);
  } else if (open0) {  // r(?x, _): each subject once, at the head of its list
    walk(g.rel_head_[r.value()], &Fact::rel_next, [](const Fact& x) { return x.out_prev == Graph::kNone; });
  } else {  // r(_, ?y)
    walk(g.rel_head_[r.value()], &Fact::rel_next, [](const Fact& x) { return x.in_prev == Graph::kNone; });
  }
  return found;
}

}  // namespace sg::cond
