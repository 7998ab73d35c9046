#include "graph_dot.hpp"

#include <fcntl.h>
#include <poll.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <map>
#include <sstream>
#include <system_error>

#include "sg/io/text.hpp"

extern char** environ;

namespace sg::tools {
namespace {

// A DOT double-quoted string.
std::string dot_string(std::string_view s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out + "\"";
}

// Text inside a Graphviz HTML-like label.
std::string html(std::string_view s) {
  std::string out;
  for (const char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

constexpr const char* kHeader = "#dde6f0";
constexpr const char* kChanged = "#ffb347";

}  // namespace

std::string to_dot(const std::string& title, const std::vector<io::NamedTriplet>& triplets, const DotStyle& style) {
  std::vector<std::string> objects;
  std::map<std::string, std::vector<std::string>> attributes;
  auto note = [&](const std::string& id) {
    if (attributes.emplace(id, std::vector<std::string>{}).second) objects.push_back(id);
  };
  std::vector<io::NamedTriplet> shown;
  shown.reserve(triplets.size());
  for (const io::NamedTriplet& t : triplets) {
    shown.push_back({io::printable(t.subject), io::printable(t.relation), io::printable(t.object)});
  }
  for (const io::NamedTriplet& t : shown) {
    note(t.subject);
    note(t.object);
    if (t.subject == t.object) attributes[t.subject].push_back(t.relation);
  }
  // Stacks: the objects joined by the stack relation, by union-find.
  std::map<std::string, std::string> parent;
  const auto root = [&](std::string id) {
    while (parent.count(id) != 0 && parent[id] != id) id = parent[id];
    return id;
  };
  if (!style.stack_relation.empty()) {
    for (const io::NamedTriplet& t : shown) {
      if (t.relation != style.stack_relation || t.subject == t.object) continue;
      parent.emplace(t.subject, t.subject);
      parent.emplace(t.object, t.object);
      const std::string a = root(t.subject), b = root(t.object);
      if (a != b) parent[a] = b;
    }
  }
  std::map<std::string, std::vector<std::string>> stacks;  // root -> objects, in order
  for (const std::string& id : objects) {
    if (parent.count(id) != 0) stacks[root(id)].push_back(id);
  }
  const auto changed = [&](const std::string& id) { return style.changed_objects.count(id) != 0; };

  std::ostringstream d;
  d << "digraph scene_graph {\n"
    << "  graph [label=" << dot_string(io::printable(title)) << ", labelloc=t, rankdir=TB, fontname=\"Helvetica\"];\n"
    << "  node [shape=plain, fontname=\"Helvetica\"];\n"
    << "  edge [fontname=\"Helvetica\", fontsize=10];\n";
  const auto node = [&](const std::string& id, const char* indent) {
    d << indent << dot_string(id) << " [label=<<TABLE BORDER=\"0\" CELLBORDER=\"1\" CELLSPACING=\"0\" CELLPADDING=\"4\">"
      << "<TR><TD BGCOLOR=\"" << (changed(id) ? kChanged : kHeader) << "\"><B>" << html(id) << "</B></TD></TR>";
    const std::vector<std::string>& attrs = attributes[id];
    if (!attrs.empty()) {
      d << "<TR><TD ALIGN=\"LEFT\" BALIGN=\"LEFT\">";
      for (std::size_t i = 0; i < attrs.size(); ++i) d << (i == 0 ? "" : "<BR/>") << html(attrs[i]);
      d << "</TD></TR>";
    }
    d << "</TABLE>>, id=" << dot_string("object:" + id) << "];\n";
  };
  std::size_t n = 0;
  for (const auto& [r, members] : stacks) {
    d << "  subgraph " << dot_string("cluster_stack_" + std::to_string(++n)) << " {\n"
      << "    label=\"stack\"; style=\"rounded,dashed\"; color=\"#8899aa\"; fontsize=10;\n";
    for (const std::string& id : members) node(id, "    ");
    d << "  }\n";
  }
  for (const std::string& id : objects) {
    if (parent.count(id) == 0) node(id, "  ");
  }
  for (std::size_t i = 0; i < shown.size(); ++i) {
    const io::NamedTriplet& t = shown[i];
    if (t.subject == t.object) continue;
    d << "  " << dot_string(t.subject) << " -> " << dot_string(t.object) << " [label=" << dot_string(t.relation);
    if (style.changed_triplets.count(triplets[i]) != 0) d << ", color=\"" << kChanged << "\", penwidth=2.5";
    d << "];\n";
  }
  d << "}\n";
  return d.str();
}

ProgramRun run_program(const std::vector<std::string>& args, const std::string* input, bool capture_out) {
  ProgramRun r;
  int err[2], out[2] = {-1, -1}, in[2] = {-1, -1};
  if (pipe2(err, O_CLOEXEC) != 0 || (capture_out && pipe2(out, O_CLOEXEC) != 0) ||
      (input != nullptr && pipe2(in, O_CLOEXEC) != 0)) {
    r.spawn_error = errno;
    return r;
  }
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  if (input != nullptr) {
    posix_spawn_file_actions_adddup2(&fa, in[0], 0);
  } else {
    posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  }
  if (capture_out) {
    posix_spawn_file_actions_adddup2(&fa, out[1], 1);
  } else {
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  }
  posix_spawn_file_actions_adddup2(&fa, err[1], 2);
  std::vector<char*> argv;
  argv.reserve(args.size() + 1);
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  close(err[1]);
  if (capture_out) close(out[1]);
  if (input != nullptr) close(in[0]);
  if (rc != 0) {
    close(err[0]);
    if (capture_out) close(out[0]);
    if (input != nullptr) close(in[1]);
    r.spawn_error = rc;
    return r;
  }
  // Feed stdin and drain stdout and stderr together: a program that writes
  // before it has read all its input must not block either side.
  std::size_t written = 0;
  int in_fd = input != nullptr ? in[1] : -1;
  if (in_fd >= 0 && input->empty()) {
    close(in_fd);
    in_fd = -1;
  }
  int out_fd = capture_out ? out[0] : -1, err_fd = err[0];
  char buf[8192];
  while (in_fd >= 0 || out_fd >= 0 || err_fd >= 0) {
    pollfd fds[3];
    nfds_t count = 0;
    if (in_fd >= 0) fds[count++] = {in_fd, POLLOUT, 0};
    if (out_fd >= 0) fds[count++] = {out_fd, POLLIN, 0};
    if (err_fd >= 0) fds[count++] = {err_fd, POLLIN, 0};
    if (poll(fds, count, -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (nfds_t i = 0; i < count; ++i) {
      if (fds[i].revents == 0) continue;
      if (fds[i].fd == in_fd) {
        const ssize_t n = write(in_fd, input->data() + written, input->size() - written);
        if (n > 0) written += static_cast<std::size_t>(n);
        if ((n < 0 && errno != EINTR && errno != EAGAIN) || written == input->size()) {
          close(in_fd);
          in_fd = -1;
        }
        continue;
      }
      const ssize_t n = read(fds[i].fd, buf, sizeof buf);
      if (n > 0) {
        (fds[i].fd == out_fd ? r.out : r.err).append(buf, static_cast<std::size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        close(fds[i].fd);
        (fds[i].fd == out_fd ? out_fd : err_fd) = -1;
      }
    }
  }
  if (in_fd >= 0) close(in_fd);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  return r;
}

Expected<std::string> svg_of(const std::string& dot_text) {
  const ProgramRun run = run_program({"dot", "-Tsvg"}, &dot_text, true);
  if (run.spawn_error != 0) {
    return Error{std::string("cannot run Graphviz's 'dot': ") + std::generic_category().message(run.spawn_error)};
  }
  if (run.exit_code != 0) return Error{"Graphviz's 'dot' failed (exit " + std::to_string(run.exit_code) + "): " + run.err};
  return run.out;
}

}  // namespace sg::tools
