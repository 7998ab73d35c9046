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
#include <variant>
#include <vector>

#include "graph_dot.hpp"
#include "sg/io/cli.hpp"
#include "sg/io/command_line.hpp"
#include "sg/dds/dds_edge.hpp"
#include "sg/dds/graph_subscriber.hpp"
#include "sg/io/text.hpp"
#include "sg/io/graph_format.hpp"
#include "sg/dds/options.hpp"
#include "sg/dds/pose_publisher.hpp"
#include "sg/number_text.hpp"

namespace sg::tools {
namespace {

constexpr const char* kDescription = R"(Follows the scene graph of a cell (rt/sg/<cell>/scene_graph, transient-local:
the current graph arrives at once, also when sgd started long before; and its
events) and renders it with Graphviz: one node per object, its id on top and
its attributes listed below it, and one labelled arrow per relation, subject
-> object. Renders again on every change; each file is written beside FILE
and renamed over it, so a viewer never sees half a picture. Names that are
not printable are drawn escaped (\xNN).
Exit 0 after at least one picture, 1 if none was made (no graph came: it
names the cells it saw; or Graphviz failed), 2 on bad arguments, an output
directory that does not exist, or a DDS config Cyclone refuses.)";

enum class OutputKind { kDot, kSvg, kPng };

struct Options {
  std::filesystem::path out;
  OutputKind kind = OutputKind::kDot;
  bool once = false;
  std::string cell = dds::kDefaultCell;
  std::optional<double> timeout_s;
  std::optional<std::filesystem::path> dds_config;
};

// The suffix of the name, in lower case (".svg").
std::string lower_extension(const std::filesystem::path& out) {
  std::string ext = out.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

// The picture's format from the name's suffix (any case), or nullopt.
std::optional<OutputKind> output_kind(const std::filesystem::path& out) {
  const std::string ext = lower_extension(out);
  if (ext == ".svg") return OutputKind::kSvg;
  if (ext == ".png") return OutputKind::kPng;
  if (ext == ".dot" || ext == ".gv") return OutputKind::kDot;
  return std::nullopt;
}

// "" if --out names a file that can be written in an existing directory,
// else the reason.
std::string check_out_place(const std::filesystem::path& out) {
  const std::filesystem::path dir = out.has_parent_path() ? out.parent_path() : std::filesystem::path(".");
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return "--out " + out.string() + ": no directory " + dir.string();
  if (std::filesystem::is_directory(out, ec)) return "--out " + out.string() + " is a directory";
  return "";
}

// Options from argv; an exit code instead when the tool must stop here.
std::variant<Options, int> parse_options(int argc, char** argv) {
  Options o;
  cli::CommandLine line("sg dot", kDescription);
  CLI::App& app = line.app();
  app.add_option("--out", o.out,
                 "FILE.svg or FILE.png (rendered by Graphviz's 'dot'\n"
                 "program), or FILE.dot (or .gv: the DOT text only)")
      ->option_text("FILE REQUIRED")
      ->required();
  app.add_flag("--once", o.once, "exit after the first picture");
  add_cell_option(app, o.cell)->description("the cell; default: thesis_cell");
  app.add_option("--timeout", o.timeout_s,
                 "exit after S seconds without a change (before\n"
                 "the first: S seconds after the start); default: run\n"
                 "until SIGINT or SIGTERM")
      ->option_text("S")
      ->check(cli::positive_number());
  add_dds_config_option(app, o.dds_config);
  if (const auto exit = line.parse(argc, argv)) return *exit;
  const std::optional<OutputKind> kind = output_kind(o.out);
  if (!kind) return line.usage_error("--out " + o.out.string() + ": the name must end in .svg, .png or .dot (the format)");
  o.kind = *kind;
  if (const std::string why = check_out_place(o.out); !why.empty()) return line.usage_error(why);
  return o;
}

struct Snapshot {
  std::uint64_t cycle = 0;
  std::int64_t stamp_ns = 0;  // the pose time the graph stands at
  std::vector<io::NamedTriplet> triplets;
};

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

// The picture's label: the cell, cycle, time and size.
std::string title(const std::string& cell, const Snapshot& s) {
  std::ostringstream label;
  label << cell << ": cycle " << s.cycle << ", t=" << io::format_time_text(s.stamp_ns) << ", " << s.triplets.size()
        << (s.triplets.size() == 1 ? " triplet" : " triplets");
  return label.str();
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

// For .svg and .png: whether Graphviz's 'dot' runs (said on stderr if not).
bool graphviz_runs(const Options& o) {
  if (o.kind == OutputKind::kDot) return true;
  const ProgramRun probe = run_program({"dot", "-V"});
  if (probe.spawn_error == 0 && probe.exit_code == 0) return true;
  std::cerr << "sg dot: Graphviz's 'dot' program is needed for " << lower_extension(o.out) << " and cannot be run ("
            << (probe.spawn_error != 0 ? std::generic_category().message(probe.spawn_error) : probe.err)
            << "); install Graphviz (Debian: apt-get install graphviz), or write --out FILE.dot\n";
  return false;
}

// What the rendering came to.
struct Outcome {
  std::uint64_t renders = 0;
  std::optional<Snapshot> last_rendered;
  bool failed = false;  // a picture could not be made (reported)
};

// The graph as the records of the stream leave it (a whole graph, then its
// changes), in order of first appearance; true if it changed.
bool apply_records(const std::vector<dds::GraphFollower::Record>& records, std::optional<Snapshot>& graph) {
  for (const auto& r : records) {
    if (r.kind == dds::GraphFollower::Record::Kind::kGraph || !graph) {
      graph = Snapshot{r.cycle, r.stamp_ns, r.triplets};
      if (r.kind == dds::GraphFollower::Record::Kind::kGraph) continue;
    }
    auto& list = graph->triplets;
    for (const auto& t : r.removed) list.erase(std::remove(list.begin(), list.end(), t), list.end());
    list.insert(list.end(), r.added.begin(), r.added.end());
    graph->cycle = r.cycle;
    graph->stamp_ns = r.stamp_ns;
  }
  return !records.empty();
}

// Renders the graph on every change until stopped, after the first picture
// with --once, or --timeout after the last change. When changes come faster
// than Graphviz renders, the newest graph is drawn, not every one.
Outcome render_snapshots(const Options& o, dds::GraphSubscriber& subscriber) {
  using Clock = std::chrono::steady_clock;
  auto last_snapshot = Clock::now();
  const bool has_timeout = o.timeout_s.has_value();
  const auto timeout =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.timeout_s.value_or(0)));
  Outcome outcome;
  std::optional<Snapshot> graph;
  while (!stop_requested()) {
    const auto now = Clock::now();
    if (has_timeout && now - last_snapshot >= timeout) break;
    auto wait = std::chrono::milliseconds(100);
    if (has_timeout) {
      wait = std::min(wait, std::chrono::duration_cast<std::chrono::milliseconds>(last_snapshot + timeout - now) +
                                std::chrono::milliseconds(1));
    }
    if (!apply_records(subscriber.poll(wait), graph)) continue;
    last_snapshot = Clock::now();
    const std::string why = render(o, to_dot(title(o.cell, *graph), graph->triplets));
    if (!why.empty()) {
      if (stop_requested()) break;  // Ctrl-C reached Graphviz too
      std::cerr << "sg dot: " << why << '\n';
      outcome.failed = true;
      return outcome;
    }
    ++outcome.renders;
    outcome.last_rendered = graph;
    if (o.once) break;
  }
  return outcome;
}

// The summary on stderr, and the exit code.
int report(const Options& o, const dds::Participant& participant, const Outcome& outcome) {
  if (outcome.renders == 0) {
    std::cerr << "sg dot: no scene graph of cell " << o.cell << " came";
    if (o.timeout_s && !stop_requested()) std::cerr << " within " << number_text(*o.timeout_s) << " s";
    const std::vector<std::string> cells = participant.cells_seen(std::chrono::milliseconds(200));
    if (cells.empty()) {
      std::cerr << "; is sgd running for this cell, with the same --dds-config?";
    } else {
      std::string list;
      for (const std::string& c : cells) list += (list.empty() ? "" : ", ") + c;
      std::cerr << "; cells whose graph is in this DDS domain: " << list;
    }
    std::cerr << '\n';
    return cli::kExitFailure;
  }
  std::cerr << "sg dot: " << outcome.renders << (outcome.renders == 1 ? " picture" : " pictures") << " of cell "
            << o.cell << " written to " << o.out.string() << " (last: cycle " << outcome.last_rendered->cycle << ", "
            << outcome.last_rendered->triplets.size() << " triplets)\n";
  return cli::kExitOk;
}

// Renders the cell's graph as it changes; see kDescription.
int run(const Options& o) {
  if (!graphviz_runs(o)) return cli::kExitFailure;
  install_stop_handlers();
  bool bad_config = false;
  Expected<dds::Participant> participant = dds::Participant::create(o.dds_config, o.cell, &bad_config);
  if (!participant) {
    std::cerr << "sg dot: " << participant.error().message << '\n';
    return bad_config ? cli::kExitBadInput : cli::kExitFailure;
  }
  Expected<dds::GraphSubscriber> subscriber = dds::GraphSubscriber::create(*participant);
  if (!subscriber) {
    std::cerr << "sg dot: " << subscriber.error().message << '\n';
    return cli::kExitFailure;
  }
  const Outcome outcome = render_snapshots(o, *subscriber);
  if (outcome.failed) return cli::kExitFailure;
  return report(o, *participant, outcome);
}

}  // namespace

int dot_main(int argc, char** argv) {
  auto options = parse_options(argc, argv);
  if (const int* exit = std::get_if<int>(&options)) return *exit;
  return run(std::get<Options>(options));
}

}  // namespace sg::tools
