// sg dot: renders the live scene graph of a cell with Graphviz, again on
// every new snapshot. A separate process, far from sgd's cycle thread; each
// picture is written beside the target and renamed over it, so a viewer that
// reloads the file never reads half of one.

#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <iomanip>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include "sg/io/cli.hpp"
#include "sg/dds/dds_edge.hpp"
#include "sg/io/graph_format.hpp"
#include "sg/dds/options.hpp"
#include "sg/dds/pose_publisher.hpp"
#include "sg/suggest.hpp"

extern char** environ;

namespace sg::tools {
namespace {

constexpr const char* kUsage = R"(usage: sg dot --out FILE.{svg,png,dot} [--once] [--cell NAME] [--timeout S]
              [--dds-config FILE.xml]

Subscribes to the scene graph of a cell (rt/sg/scene_graph, transient-local:
the current graph arrives at once, also when sgd started long before) and
renders it with Graphviz: one node per object, its id on top and its
attributes listed below it, and one labelled arrow per relation, subject ->
object. Renders again on every new snapshot; each file is written beside
FILE and renamed over it, so a viewer never sees half a picture.

  --out FILE          FILE.svg or FILE.png (rendered by Graphviz's 'dot'
                      program), or FILE.dot (or .gv: the DOT text only)
  --once              exit after the first picture
  --cell NAME         the cell; snapshots of other cells are ignored;
                      default: thesis_cell
  --timeout S         exit after S seconds without a new snapshot (before
                      the first: S seconds after the start); default: run
                      until SIGINT or SIGTERM
  --dds-config XML    a Cyclone DDS config (e.g. config/dds/loopback.xml);
                      default: CYCLONEDDS_URI or Cyclone's own defaults

Exit 0 after at least one picture, 1 if none was made (no snapshot came, or
Graphviz failed), 2 on bad arguments or an output directory that does not
exist.
)";

int usage_error(const std::string& message) {
  std::cerr << "sg dot: " << message << "\n(run 'sg dot --help' for the options)\n";
  return cli::kExitBadInput;
}

enum class OutputKind { kDot, kSvg, kPng };

struct Options {
  std::filesystem::path out;
  OutputKind kind = OutputKind::kDot;
  bool once = false;
  std::string cell = dds::kDefaultCell;
  std::optional<double> timeout_s;
  std::optional<std::filesystem::path> dds_config;
};

struct Snapshot {
  std::uint64_t cycle = 0;
  std::int64_t stamp_ns = 0;  // dds::graph_stamp_ns()
  std::vector<io::NamedTriplet> triplets;
};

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
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// The graph as DOT: objects in order of first appearance, each a two-part
// box (id; attributes), relations as labelled arrows. rankdir TB puts the
// subject of on_top_of and holding above its object, as in the cell.
std::string to_dot(const std::string& cell, const Snapshot& s) {
  std::vector<std::string> objects;
  std::map<std::string, std::vector<std::string>> attributes;
  auto note = [&](const std::string& id) {
    if (attributes.emplace(id, std::vector<std::string>{}).second) objects.push_back(id);
  };
  for (const io::NamedTriplet& t : s.triplets) {
    note(t.subject);
    note(t.object);
    if (t.subject == t.object) attributes[t.subject].push_back(t.relation);
  }
  std::ostringstream label;
  label << cell << ": cycle " << s.cycle << ", t=" << io::format_time_text(s.stamp_ns) << ", " << s.triplets.size()
        << (s.triplets.size() == 1 ? " triplet" : " triplets");

  std::ostringstream d;
  d << "digraph scene_graph {\n"
    << "  graph [label=" << dot_string(label.str()) << ", labelloc=t, rankdir=TB, fontname=\"Helvetica\"];\n"
    << "  node [shape=plain, fontname=\"Helvetica\"];\n"
    << "  edge [fontname=\"Helvetica\", fontsize=10];\n";
  for (const std::string& id : objects) {
    d << "  " << dot_string(id) << " [label=<<TABLE BORDER=\"0\" CELLBORDER=\"1\" CELLSPACING=\"0\" CELLPADDING=\"4\">"
      << "<TR><TD BGCOLOR=\"#dde6f0\"><B>" << html(id) << "</B></TD></TR>";
    const std::vector<std::string>& attrs = attributes[id];
    if (!attrs.empty()) {
      d << "<TR><TD ALIGN=\"LEFT\" BALIGN=\"LEFT\">";
      for (std::size_t i = 0; i < attrs.size(); ++i) d << (i == 0 ? "" : "<BR/>") << html(attrs[i]);
      d << "</TD></TR>";
    }
    d << "</TABLE>>];\n";
  }
  for (const io::NamedTriplet& t : s.triplets) {
    if (t.subject == t.object) continue;
    d << "  " << dot_string(t.subject) << " -> " << dot_string(t.object) << " [label=" << dot_string(t.relation)
      << "];\n";
  }
  d << "}\n";
  return d.str();
}

struct ProgramRun {
  int spawn_error = 0;  // errno of the spawn (ENOENT: not installed), 0 if it ran
  int exit_code = -1;
  std::string err;
};

// Runs a program (found on PATH) without a shell, stdin and stdout on
// /dev/null, and collects its stderr.
ProgramRun run_program(const std::vector<std::string>& args) {
  ProgramRun r;
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) {
    r.spawn_error = errno;
    return r;
  }
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&fa, fds[1], 2);
  std::vector<char*> argv;
  argv.reserve(args.size() + 1);
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  close(fds[1]);
  if (rc != 0) {
    close(fds[0]);
    r.spawn_error = rc;
    return r;
  }
  char buf[4096];
  while (true) {
    const ssize_t n = read(fds[0], buf, sizeof buf);
    if (n > 0) {
      r.err.append(buf, static_cast<std::size_t>(n));
    } else if (n == 0 || errno != EINTR) {
      break;
    }
  }
  close(fds[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  return r;
}

// A fresh hidden file beside `target` (same directory, so rename() is
// atomic), with the permissions a new file would get under the umask.
std::optional<std::filesystem::path> temp_beside(const std::filesystem::path& target, const char* tag,
                                                 std::string& why) {
  const std::filesystem::path dir = target.has_parent_path() ? target.parent_path() : std::filesystem::path(".");
  std::string pattern = (dir / ("." + target.filename().string() + "." + tag + ".XXXXXX")).string();
  const int fd = mkstemp(pattern.data());
  if (fd < 0) {
    why = "cannot create a file in " + dir.string() + " (" + std::generic_category().message(errno) + ")";
    return std::nullopt;
  }
  const mode_t mask = umask(0);
  umask(mask);
  fchmod(fd, 0666 & ~mask);
  close(fd);
  return std::filesystem::path(pattern);
}

bool write_text(const std::filesystem::path& file, const std::string& text) {
  std::FILE* f = std::fopen(file.c_str(), "wb");
  if (f == nullptr) return false;
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  return std::fclose(f) == 0 && ok;
}

// Writes the picture of `dot_text` to opt.out. Returns "" or the reason.
std::string render(const Options& opt, const std::string& dot_text) {
  std::string why;
  const std::optional<std::filesystem::path> out_tmp = temp_beside(opt.out, "tmp", why);
  if (!out_tmp) return why;
  std::error_code ec;
  if (opt.kind == OutputKind::kDot) {
    if (!write_text(*out_tmp, dot_text)) {
      std::filesystem::remove(*out_tmp, ec);
      return "cannot write " + out_tmp->string() + " (" + std::generic_category().message(errno) + ")";
    }
  } else {
    const std::optional<std::filesystem::path> dot_tmp = temp_beside(opt.out, "gv", why);
    if (!dot_tmp) {
      std::filesystem::remove(*out_tmp, ec);
      return why;
    }
    if (!write_text(*dot_tmp, dot_text)) {
      std::filesystem::remove(*out_tmp, ec);
      std::filesystem::remove(*dot_tmp, ec);
      return "cannot write " + dot_tmp->string() + " (" + std::generic_category().message(errno) + ")";
    }
    const char* format = opt.kind == OutputKind::kSvg ? "-Tsvg" : "-Tpng";
    const ProgramRun run = run_program({"dot", format, "-o", out_tmp->string(), dot_tmp->string()});
    std::filesystem::remove(*dot_tmp, ec);
    if (run.spawn_error != 0 || run.exit_code != 0) {
      std::filesystem::remove(*out_tmp, ec);
      if (run.spawn_error != 0)
        return std::string("cannot run Graphviz's 'dot': ") + std::generic_category().message(run.spawn_error);
      return "Graphviz's 'dot' failed (exit " + std::to_string(run.exit_code) + "): " + run.err;
    }
  }
  std::filesystem::rename(*out_tmp, opt.out, ec);
  if (ec) {
    std::filesystem::remove(*out_tmp, ec);
    return "cannot rename the picture onto " + opt.out.string() + " (" + ec.message() + ")";
  }
  return "";
}

}  // namespace

int dot_main(int argc, char** argv) {
  Options opt;
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      return cli::kExitOk;
    }
    if (a == "--once") {
      opt.once = true;
      continue;
    }
    const bool known = a == "--out" || a == "--cell" || a == "--timeout" || a == "--dds-config";
    if (!known) {
      if (!a.starts_with("-"))
        return usage_error("unexpected argument '" + std::string(a) + "'; the picture is given with --out");
      return usage_error("unknown option '" + std::string(a) + "'" +
                         did_you_mean(a, {"--out", "--once", "--cell", "--timeout", "--dds-config", "--help"}));
    }
    if (i + 1 >= argc) return usage_error(std::string(a) + " needs a value");
    const std::string_view v = argv[++i];
    if (a == "--out") {
      opt.out = std::string(v);
    } else if (a == "--cell") {
      if (const std::string why = check_cell_name(v); !why.empty()) return usage_error(why);
      opt.cell = std::string(v);
    } else if (a == "--timeout") {
      opt.timeout_s = cli::parse_number(v);
      if (!opt.timeout_s || *opt.timeout_s <= 0) {
        return usage_error("--timeout needs a positive number of seconds, not '" + std::string(v) + "'");
      }
    } else if (a == "--dds-config") {
      if (const std::string why = check_dds_config(std::string(v)); !why.empty()) return usage_error(why);
      opt.dds_config = std::string(v);
    }
  }
  if (opt.out.empty()) return usage_error("--out FILE.svg, FILE.png or FILE.dot is required");
  std::string ext = opt.out.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".svg") {
    opt.kind = OutputKind::kSvg;
  } else if (ext == ".png") {
    opt.kind = OutputKind::kPng;
  } else if (ext == ".dot" || ext == ".gv") {
    opt.kind = OutputKind::kDot;
  } else {
    return usage_error("--out " + opt.out.string() + ": the name must end in .svg, .png or .dot (the format)");
  }
  {
    const std::filesystem::path dir = opt.out.has_parent_path() ? opt.out.parent_path() : std::filesystem::path(".");
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec)) {
      return usage_error("--out " + opt.out.string() + ": no directory " + dir.string());
    }
    if (std::filesystem::is_directory(opt.out, ec)) return usage_error("--out " + opt.out.string() + " is a directory");
  }
  if (opt.kind != OutputKind::kDot) {
    const ProgramRun probe = run_program({"dot", "-V"});
    if (probe.spawn_error != 0 || probe.exit_code != 0) {
      std::cerr << "sg dot: Graphviz's 'dot' program is needed for " << ext << " and cannot be run ("
                << (probe.spawn_error != 0 ? std::generic_category().message(probe.spawn_error) : probe.err)
                << "); install Graphviz (Debian: apt-get install graphviz), or write --out FILE.dot\n";
      return cli::kExitFailure;
    }
  }

  install_stop_handlers();
  Expected<dds::Participant> participant = dds::Participant::create(opt.dds_config);
  if (!participant) {
    std::cerr << "sg dot: " << participant.error().message << '\n';
    return opt.dds_config ? cli::kExitBadInput : cli::kExitFailure;
  }
  Expected<dds_entity_t> reader = participant->reader(dds::Topic::kSceneGraph);
  if (!reader) {
    std::cerr << "sg dot: " << reader.error().message << '\n';
    return cli::kExitFailure;
  }
  const dds::Waiter waiter(*participant, {*reader});

  using Clock = std::chrono::steady_clock;
  const auto started = Clock::now();
  auto last_snapshot = started;
  const bool has_timeout = opt.timeout_s.has_value();
  const auto timeout =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(opt.timeout_s.value_or(0)));
  std::uint64_t renders = 0;
  std::optional<Snapshot> last_rendered;
  std::set<std::string> other_cells;

  while (!stop_requested()) {
    const auto now = Clock::now();
    if (has_timeout && now - last_snapshot >= timeout) break;
    auto wait = std::chrono::milliseconds(100);
    if (has_timeout) {
      wait = std::min(wait, std::chrono::duration_cast<std::chrono::milliseconds>(last_snapshot + timeout - now) +
                                std::chrono::milliseconds(1));
    }
    waiter.wait(wait);
    // Only the newest snapshot matters: render that one.
    std::optional<Snapshot> newest;
    dds::take_each<sg_msgs_msg_dds__SceneGraph_>(*reader, [&](const sg_msgs_msg_dds__SceneGraph_& m) {
      if (opt.cell != m.cell) {
        if (other_cells.size() < 8) other_cells.insert(m.cell);
        return;
      }
      newest = Snapshot{m.cycle, dds::graph_stamp_ns(m.stamp), dds::to_triplets(m.triplets)};
    });
    if (!newest) continue;
    last_snapshot = Clock::now();
    const std::string why = render(opt, to_dot(opt.cell, *newest));
    if (!why.empty()) {
      if (stop_requested()) break;  // Ctrl-C reached Graphviz too
      std::cerr << "sg dot: " << why << '\n';
      return cli::kExitFailure;
    }
    ++renders;
    last_rendered = std::move(newest);
    if (opt.once) break;
  }

  if (renders == 0) {
    std::cerr << "sg dot: no scene graph of cell " << opt.cell << " came";
    if (has_timeout && !stop_requested()) std::cerr << " within " << *opt.timeout_s << " s";
    std::cerr << "; is sgd running for this cell, with the same --dds-config?";
    if (!other_cells.empty()) {
      std::string cells;
      for (const std::string& c : other_cells) cells += (cells.empty() ? "" : ", ") + c;
      std::cerr << " (graphs of other cells were seen: " << cells << ")";
    }
    std::cerr << '\n';
    return cli::kExitFailure;
  }
  std::cerr << "sg dot: " << renders << (renders == 1 ? " picture" : " pictures") << " of cell " << opt.cell
            << " written to " << opt.out.string() << " (last: cycle " << last_rendered->cycle << ", "
            << last_rendered->triplets.size() << " triplets)\n";
  return cli::kExitOk;
}

}  // namespace sg::tools
