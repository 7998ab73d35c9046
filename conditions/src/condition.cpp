#include "sg/conditions/condition.hpp"

#include <algorithm>
#include <cctype>
#include <set>

#include "sg/suggest.hpp"

namespace sg::cond {
namespace {

struct Token {
  enum class Kind { kName, kVariable, kWildcard, kOpen, kClose, kComma, kColon, kEnd };
  Kind kind = Kind::kEnd;
  std::string text;  // kName: the name; kVariable: the name without '?'
  Span span;
};

bool name_start(char c) { return std::isalpha(static_cast<unsigned char>(c)) != 0 || c == '_'; }
bool name_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_'; }

std::uint32_t col(std::size_t at) { return static_cast<std::uint32_t>(at + 1); }

// Splits the text into tokens; a character that starts none is a problem.
Expected<std::vector<Token>> tokens_of(std::string_view text, Problem& problem) {
  std::vector<Token> out;
  std::size_t i = 0;
  while (i < text.size()) {
    const char c = text[i];
    if (std::isspace(static_cast<unsigned char>(c)) != 0) {
      ++i;
      continue;
    }
    const std::size_t start = i;
    Token t;
    if (c == '(' || c == ')' || c == ',' || c == ':') {
      t.kind = c == '(' ? Token::Kind::kOpen : c == ')' ? Token::Kind::kClose : c == ',' ? Token::Kind::kComma
                                                                                       : Token::Kind::kColon;
      ++i;
    } else if (c == '?') {
      ++i;
      while (i < text.size() && name_char(text[i])) ++i;
      if (i == start + 1 || !name_start(text[start + 1])) {
        problem = {{col(start), 1}, "'?' starts a variable: a name follows it, as ?x"};
        return Error{problem.message};
      }
      t.kind = Token::Kind::kVariable;
      t.text = std::string(text.substr(start + 1, i - start - 1));
    } else if (name_start(c)) {
      while (i < text.size() && name_char(text[i])) ++i;
      t.text = std::string(text.substr(start, i - start));
      t.kind = t.text == "_" ? Token::Kind::kWildcard : Token::Kind::kName;
    } else {
      problem = {{col(start), 1},
                 "unexpected character '" + std::string(1, c) +
                     "' (a condition is made of names, ?variables, _, parentheses, commas and and/or/not/exists/forall)"};
      return Error{problem.message};
    }
    t.span = {col(start), static_cast<std::uint32_t>(i - start)};
    out.push_back(std::move(t));
  }
  Token end;
  end.span = {col(text.size()), 1};
  out.push_back(end);
  return out;
}

bool is_keyword(const Token& t, std::string_view word) { return t.kind == Token::Kind::kName && t.text == word; }

class Parser {
 public:
  Parser(std::string_view text, const CellModel& model, std::vector<Token> tokens, Problem& problem,
         std::span<const std::string> given)
      : model_(model), tokens_(std::move(tokens)), problem_(problem), given_(given) {
    c_.text = text;
    for (const ObjectType& t : model.types()) type_names_.emplace_back(t.name);
    for (const Relation& r : model.relations()) relation_names_.emplace_back(r.name);
  }

  Expected<Condition> run() {
    const auto root = disjunction();
    if (!root) return root.error();
    if (peek().kind != Token::Kind::kEnd) return fail(peek().span, "expected the end of the condition, or 'and', 'or', ','");
    c_.root = *root;
    if (auto safe = check_negation(); !safe) return safe.error();
    return std::move(c_);
  }

 private:
  const Token& peek() const { return tokens_[at_]; }
  const Token& next() { return tokens_[at_ < tokens_.size() - 1 ? at_++ : at_]; }

  Error fail(Span span, std::string message) {
    problem_ = {span, std::move(message)};
    return Error{problem_.message};
  }

  std::uint32_t add(Node n) {
    c_.nodes.push_back(std::move(n));
    return static_cast<std::uint32_t>(c_.nodes.size() - 1);
  }

  // A run of `sub` joined by one of the joiners into a node of `kind` (or
  // the one operand alone).
  template <typename Sub, typename IsJoin>
  Expected<std::uint32_t> joined(Node::Kind kind, Sub sub, IsJoin is_join) {
    const Span first = peek().span;
    auto left = (this->*sub)();
    if (!left) return left.error();
    if (!is_join(peek())) return *left;
    Node n;
    n.kind = kind;
    n.span = first;
    n.children.push_back(*left);
    while (is_join(peek())) {
      next();
      auto right = (this->*sub)();
      if (!right) return right.error();
      n.children.push_back(*right);
    }
    const Span last = c_.nodes[n.children.back()].span;
    n.span.length = last.column + last.length - first.column;
    return add(std::move(n));
  }

  Expected<std::uint32_t> disjunction() {
    return joined(Node::Kind::kOr, &Parser::conjunction, [](const Token& t) { return is_keyword(t, "or"); });
  }
  Expected<std::uint32_t> conjunction() {
    return joined(Node::Kind::kAnd, &Parser::unary,
                  [](const Token& t) { return t.kind == Token::Kind::kComma || is_keyword(t, "and"); });
  }

  Expected<std::uint32_t> unary() {
    const Token& t = peek();
    if (is_keyword(t, "not")) {
      next();
      auto child = unary();
      if (!child) return child.error();
      Node n;
      n.kind = Node::Kind::kNot;
      n.span = {t.span.column, c_.nodes[*child].span.column + c_.nodes[*child].span.length - t.span.column};
      n.children.push_back(*child);
      return add(std::move(n));
    }
    if (is_keyword(t, "exists") || is_keyword(t, "forall")) return quantifier();
    if (t.kind == Token::Kind::kOpen) {
      next();
      auto inner = disjunction();
      if (!inner) return inner.error();
      if (peek().kind != Token::Kind::kClose) return fail(peek().span, "expected ')' to close the '(' at column " + std::to_string(t.span.column));
      next();
      return inner;
    }
    if (t.kind == Token::Kind::kName) {
      if (t.text == "and" || t.text == "or") return fail(t.span, "'" + t.text + "' needs a condition before it");
      return atom();
    }
    if (t.kind == Token::Kind::kEnd) return fail(t.span, "the condition ends where an atom, 'not', 'exists', 'forall' or '(' should come");
    return fail(t.span, "expected an atom such as on_top_of(cube_1, cube_2), or 'not', 'exists', 'forall', '('");
  }

  // ?x or ?x:type: the variable's index (declared on first sight).
  Expected<std::uint32_t> variable(const Token& var) {
    std::optional<TypeId> type;
    std::string type_name;
    Span span = var.span;
    if (peek().kind == Token::Kind::kColon) {
      next();
      const Token& name = next();
      if (name.kind != Token::Kind::kName) return fail(name.span, "a type name follows ':', as ?x:cube");
      type = model_.find_type(name.text);
      if (!type) {
        return fail(name.span, "unknown type '" + name.text + "'" + did_you_mean(name.text, type_names_) +
                                   "; the cell's types are " + list(type_names_));
      }
      type_name = name.text;
      span.length = name.span.column + name.span.length - var.span.column;
    }
    for (std::uint32_t i = 0; i < c_.variables.size(); ++i) {
      Variable& v = c_.variables[i];
      if (v.name != var.text) continue;
      if (type) {
        if (v.type && *v.type != *type) {
          return fail(span, "?" + v.name + " is a " + v.type_name + " at column " + std::to_string(v.span.column) +
                                ", not a " + type_name + ": one variable has one type");
        }
        v.type = type;
        v.type_name = type_name;
      }
      return i;
    }
    c_.variables.push_back(Variable{var.text, type, type_name, false, span});
    return static_cast<std::uint32_t>(c_.variables.size() - 1);
  }

  Expected<std::uint32_t> quantifier() {
    const Token& word = next();
    Node n;
    n.kind = word.text == "exists" ? Node::Kind::kExists : Node::Kind::kForall;
    n.span = word.span;
    while (peek().kind == Token::Kind::kVariable) {
      const Token& var = next();
      if (std::any_of(c_.variables.begin(), c_.variables.end(), [&](const Variable& v) { return v.name == var.text; })) {
        return fail(var.span, "?" + var.text + " is used before this " + word.text +
                                  " binds it: give the bound variable a name of its own");
      }
      auto v = variable(var);
      if (!v) return v.error();
      c_.variables[*v].quantified = true;
      n.bound.push_back(*v);
      if (peek().kind == Token::Kind::kComma) next();
    }
    if (n.bound.empty()) return fail(peek().span, "'" + word.text + "' binds variables: " + word.text + " ?y:cube (...)");
    if (peek().kind != Token::Kind::kOpen) {
      return fail(peek().span, "expected '(' and the condition " + word.text + " ranges over, as " + word.text +
                                   " ?y:cube (on_top_of(?y, cube_1))");
    }
    const Span open = next().span;
    binders_.push_back(n.bound);
    auto body = disjunction();
    binders_.pop_back();
    if (!body) return body.error();
    if (peek().kind != Token::Kind::kClose) return fail(peek().span, "expected ')' to close the '(' at column " + std::to_string(open.column));
    const Span close = next().span;
    n.span.length = close.column + 1 - n.span.column;
    n.children.push_back(*body);
    return add(std::move(n));
  }

  Expected<std::uint32_t> atom() {
    const Token& name = next();
    Node n;
    n.kind = Node::Kind::kAtom;
    n.relation = name.text;
    n.span = name.span;
    const std::optional<RelationId> rel = model_.find_relation(name.text);
    if (!rel) {
      return fail(name.span, "unknown relation '" + name.text + "'" + did_you_mean(name.text, relation_names_) +
                                 "; the cell's relations are " + list(relation_names_));
    }
    n.relation_id = *rel;
    if (peek().kind != Token::Kind::kOpen) {
      return fail(peek().span, "expected '(' and the arguments of " + name.text + ", as " + example(*rel));
    }
    next();
    while (true) {
      const Token& t = next();
      Term term;
      term.span = t.span;
      if (t.kind == Token::Kind::kName) {
        term.kind = Term::Kind::kObject;
        term.name = t.text;
      } else if (t.kind == Token::Kind::kWildcard) {
        term.kind = Term::Kind::kWildcard;
        term.name = "_";
      } else if (t.kind == Token::Kind::kVariable) {
        auto v = variable(t);
        if (!v) return v.error();
        if (const auto use = bound_outside_scope(*v); use) return fail(t.span, *use);
        term.kind = Term::Kind::kVariable;
        term.name = t.text;
        term.variable = *v;
        term.span = c_.variables[*v].span.column == t.span.column ? c_.variables[*v].span : t.span;
      } else {
        return fail(t.span, "expected an object id, a ?variable or _ as an argument of " + name.text);
      }
      n.args.push_back(std::move(term));
      const Token& sep = next();
      if (sep.kind == Token::Kind::kClose) {
        n.span.length = sep.span.column + 1 - n.span.column;
        break;
      }
      if (sep.kind != Token::Kind::kComma) return fail(sep.span, "expected ',' or ')' in the arguments of " + name.text);
    }
    const Relation& r = model_.relation(*rel);
    const std::size_t arity = r.kind == SG_KIND_PREDICATE ? 2 : 1;
    if (n.args.size() != arity) {
      return fail(n.span, name.text + (arity == 1 ? " is an attribute of one object: " : " relates two objects: ") +
                              example(*rel) + ", not " + std::to_string(n.args.size()) + " argument" +
                              (n.args.size() == 1 ? "" : "s"));
    }
    return add(std::move(n));
  }

  // A variable bound by a quantifier may be used only inside it.
  std::optional<std::string> bound_outside_scope(std::uint32_t v) const {
    if (!c_.variables[v].quantified) return std::nullopt;
    for (const auto& scope : binders_) {
      if (std::find(scope.begin(), scope.end(), v) != scope.end()) return std::nullopt;
    }
    return "?" + c_.variables[v].name + " is bound by the exists/forall at column " +
           std::to_string(c_.variables[v].span.column) + " and used outside it";
  }

  std::string example(RelationId rel) const {
    const Relation& r = model_.relation(rel);
    return r.kind == SG_KIND_PREDICATE ? r.name + "(a, b)" : r.name + "(x)";
  }

  static std::string list(const std::vector<std::string_view>& names) {
    std::string out;
    for (const std::string_view n : names) out += (out.empty() ? "" : ", ") + std::string(n);
    return out;
  }

  // The variables that positive atoms of `node` bind: an atom its own, a
  // conjunction any of its parts', a disjunction those all its parts bind,
  // a negation none, a quantifier its body's but its own.
  std::set<std::uint32_t> positive(std::uint32_t node) const {
    const Node& n = c_.nodes[node];
    std::set<std::uint32_t> out;
    switch (n.kind) {
      case Node::Kind::kAtom:
        for (const Term& t : n.args) {
          if (t.kind == Term::Kind::kVariable) out.insert(t.variable);
        }
        break;
      case Node::Kind::kAnd:
        for (const std::uint32_t c : n.children) {
          const auto p = positive(c);
          out.insert(p.begin(), p.end());
        }
        break;
      case Node::Kind::kOr: {
        bool first = true;
        for (const std::uint32_t c : n.children) {
          const auto p = positive(c);
          if (first) {
            out = p;
          } else {
            std::set<std::uint32_t> both;
            std::set_intersection(out.begin(), out.end(), p.begin(), p.end(), std::inserter(both, both.begin()));
            out = std::move(both);
          }
          first = false;
        }
        break;
      }
      case Node::Kind::kNot: break;
      case Node::Kind::kExists:
      case Node::Kind::kForall:
        out = positive(n.children[0]);
        for (const std::uint32_t v : n.bound) out.erase(v);
        break;
    }
    return out;
  }

  std::optional<Problem> unsafe(std::uint32_t node, std::set<std::uint32_t> bound) const {
    const Node& n = c_.nodes[node];
    switch (n.kind) {
      case Node::Kind::kAtom: return std::nullopt;
      case Node::Kind::kNot: {
        for (const std::uint32_t v : variables_in(n.children[0])) {
          if (bound.count(v) == 0) {
            return Problem{n.span, "?" + c_.variables[v].name +
                                       " appears only under 'not': bind it in a positive atom beside it, or with "
                                       "exists/forall (closed world: 'not' alone would ask for every id that is "
                                       "not in the graph)"};
          }
        }
        return unsafe(n.children[0], bound);
      }
      case Node::Kind::kAnd: {
        const auto p = positive(node);
        bound.insert(p.begin(), p.end());
        for (const std::uint32_t c : n.children) {
          if (auto problem = unsafe(c, bound)) return problem;
        }
        return std::nullopt;
      }
      case Node::Kind::kOr:
        for (const std::uint32_t c : n.children) {
          auto inner = bound;
          const auto p = positive(c);
          inner.insert(p.begin(), p.end());
          if (auto problem = unsafe(c, inner)) return problem;
        }
        return std::nullopt;
      case Node::Kind::kExists:
      case Node::Kind::kForall:
        bound.insert(n.bound.begin(), n.bound.end());
        return unsafe(n.children[0], bound);
    }
    return std::nullopt;
  }

  // The variables of `node` that no quantifier inside it binds.
  std::set<std::uint32_t> variables_in(std::uint32_t node) const {
    std::set<std::uint32_t> out;
    const Node& n = c_.nodes[node];
    for (const Term& t : n.args) {
      if (t.kind == Term::Kind::kVariable) out.insert(t.variable);
    }
    for (const std::uint32_t c : n.children) {
      const auto inner = variables_in(c);
      out.insert(inner.begin(), inner.end());
    }
    for (const std::uint32_t v : n.bound) out.erase(v);
    return out;
  }

  Expected<Ok> check_negation() {
    auto p = positive(c_.root);
    for (std::uint32_t v = 0; v < c_.variables.size(); ++v) {
      if (std::find(given_.begin(), given_.end(), c_.variables[v].name) != given_.end()) p.insert(v);
    }
    if (auto problem = unsafe(c_.root, p)) {
      problem_ = *problem;
      return Error{problem_.message};
    }
    return Ok{};
  }

  const CellModel& model_;
  std::vector<Token> tokens_;
  std::size_t at_ = 0;
  Problem& problem_;
  Condition c_;
  std::span<const std::string> given_;
  std::vector<std::vector<std::uint32_t>> binders_;  // the variables of the enclosing quantifiers
  std::vector<std::string_view> type_names_, relation_names_;
};

}  // namespace

std::vector<std::uint32_t> Condition::free_variables() const {
  std::vector<std::uint32_t> out;
  for (std::uint32_t i = 0; i < variables.size(); ++i) {
    if (!variables[i].quantified) out.push_back(i);
  }
  return out;
}

std::vector<RelationId> Condition::relations() const {
  std::vector<RelationId> out;
  for (const Node& n : nodes) {
    if (n.kind == Node::Kind::kAtom) out.push_back(n.relation_id);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::string describe(const Problem& p, std::string_view text, std::string_view where) {
  std::string out = std::string(where) + ":" + std::to_string(p.span.column) + ": " + p.message + "\n  ";
  out += text;
  out += "\n  " + std::string(p.span.column > 0 ? p.span.column - 1 : 0, ' ') + "^";
  if (p.span.length > 1) out += std::string(p.span.length - 1, '~');
  return out;
}

Expected<Condition> parse_condition(std::string_view text, const CellModel& model, Problem* problem,
                                    std::span<const std::string> given) {
  Problem local;
  Problem& out = problem != nullptr ? *problem : local;
  auto tokens = tokens_of(text, out);
  if (!tokens) return tokens.error();
  Parser parser(text, model, std::move(*tokens), out, given);
  return parser.run();
}

}  // namespace sg::cond
