#include "sg/demonstration/task.hpp"

#include <algorithm>
#include <cctype>
#include <set>

namespace sg::demo {
namespace {

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

bool is_id_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_'; }

}  // namespace

Task task_of(const Segmentation& demonstration, const std::map<std::string, std::string>& types,
             std::string demonstration_name) {
  Task task;
  task.demonstration = std::move(demonstration_name);
  for (const Action& a : demonstration.actions) {
    Step s;
    s.gripper = a.gripper;
    s.held = a.held;
    s.objects = a.objects;
    std::set<std::string> ids(a.objects.begin(), a.objects.end());
    if (!a.gripper.empty()) ids.insert(a.gripper);
    for (const std::string& id : ids) {
      if (const auto t = types.find(id); t != types.end()) task.types[id] = t->second;
    }
    std::vector<std::string> pre, post;
    for (const NamedTriplet& t : a.before) {
      if (ids.count(t.subject) != 0 && ids.count(t.object) != 0) pre.push_back(atom_text(t));
    }
    for (const NamedTriplet& t : a.added) pre.push_back("not " + atom_text(t));
    for (const NamedTriplet& t : a.added) post.push_back(atom_text(t));
    for (const NamedTriplet& t : a.deleted) post.push_back("not " + atom_text(t));
    for (const std::string& p : pre) s.pre += (s.pre.empty() ? "" : ", ") + p;
    for (const std::string& p : post) s.post += (s.post.empty() ? "" : ", ") + p;
    if (!s.post.empty() && !s.pre.empty()) task.steps.push_back(std::move(s));
  }
  return task;
}

std::string to_toml(const Task& task) {
  std::string out = "# A task taught by demonstration (sg task learn, docs/DEMONSTRATION.md):\n"
                    "# its steps in order, each with its precondition and effects.\n[task]\ndemonstration = " +
                    quoted(task.demonstration) + "\ntypes = {";
  bool first = true;
  for (const auto& [id, type] : task.types) {
    out += (first ? " " : ", ") + id + " = " + quoted(type);
    first = false;
  }
  out += " }\n";
  for (const Step& s : task.steps) {
    out += "\n[[step]]\n";
    if (!s.gripper.empty()) out += "gripper = " + quoted(s.gripper) + "\nheld = " + quoted(s.held) + "\n";
    out += "objects = [";
    for (std::size_t i = 0; i < s.objects.size(); ++i) out += (i == 0 ? "" : ", ") + quoted(s.objects[i]);
    out += "]\npre = " + quoted(s.pre) + "\npost = " + quoted(s.post) + "\n";
  }
  return out;
}

void map_step(const Step& step, const Action& action, const std::map<std::string, std::string>& task_types,
              const std::map<std::string, std::string>& execution_types, std::map<std::string, std::string>& mapping,
              std::vector<std::string>& problems) {
  const auto taken = [&](const std::string& executed) {
    return std::any_of(mapping.begin(), mapping.end(), [&](const auto& m) { return m.second == executed; });
  };
  const auto type_of = [](const std::map<std::string, std::string>& types, const std::string& id) {
    const auto t = types.find(id);
    return t == types.end() ? std::string() : t->second;
  };
  if (!step.held.empty() && mapping.count(step.held) == 0) {
    if (action.held.empty()) {
      problems.push_back(step.held + ": the action held nothing");
    } else if (type_of(task_types, step.held) != type_of(execution_types, action.held)) {
      problems.push_back(step.held + " (a " + type_of(task_types, step.held) + "): the action moved " + action.held +
                         " (a " + type_of(execution_types, action.held) + ") instead");
    } else {
      mapping[step.held] = action.held;
    }
  }
  if (!step.gripper.empty() && mapping.count(step.gripper) == 0 && !action.gripper.empty()) {
    mapping[step.gripper] = action.gripper;
  }
  for (const std::string& o : step.objects) {
    if (mapping.count(o) != 0) continue;
    const auto type = task_types.find(o);
    std::vector<std::string> candidates;
    for (const std::string& e : action.objects) {
      const auto et = execution_types.find(e);
      if (e != action.held && !taken(e) && type != task_types.end() && et != execution_types.end() &&
          et->second == type->second) {
        candidates.push_back(e);
      }
    }
    if (candidates.size() == 1) {
      mapping[o] = candidates.front();
    } else {
      std::string list;
      for (const std::string& c : candidates) list += (list.empty() ? "" : ", ") + c;
      problems.push_back(o + (type == task_types.end() ? "" : " (a " + type->second + ")") + ": " +
                         (candidates.empty() ? "no object of its type in the action"
                                             : std::to_string(candidates.size()) + " candidates (" + list + ")") +
                         "; give it with --map " + o + "=ID");
    }
  }
}

std::string renamed(const std::string& condition, const std::map<std::string, std::string>& mapping) {
  // Inside an atom's parentheses every identifier is an argument.
  std::string out;
  int depth = 0;
  for (std::size_t i = 0; i < condition.size();) {
    const char c = condition[i];
    if (depth > 0 && is_id_char(c)) {
      std::size_t j = i;
      while (j < condition.size() && is_id_char(condition[j])) ++j;
      const std::string id = condition.substr(i, j - i);
      const auto m = mapping.find(id);
      out += m == mapping.end() ? id : m->second;
      i = j;
      continue;
    }
    if (c == '(') ++depth;
    if (c == ')') --depth;
    out += c;
    ++i;
  }
  return out;
}

}  // namespace sg::demo
