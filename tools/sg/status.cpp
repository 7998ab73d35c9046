// sg status: prints sgd's status of a cell (rt/sg/<cell>/status, once a
// second): which sgd (run, host, pid), cycles, overruns, step() time, frames
// and their sources, input errors, objects, pool use, stale objects and what
// the real-time set-up obtained — what an operator looks at first when a
// cell misbehaves, and what a test on another host reads.

#include <chrono>
#include <cstring>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>
#include <set>
#include <string>
#include <string_view>
#include <variant>

#include <nlohmann/json.hpp>

#include "status_json.hpp"
#include "sg/io/cli.hpp"
#include "sg/io/command_line.hpp"
#include "sg/dds/options.hpp"
#include "sg/dds/dds_edge.hpp"
#include "sg/io/graph_format.hpp"
#include "sg/io/text.hpp"
#include "sg/dds/pose_publisher.hpp"

namespace sg::tools {
namespace {

constexpr const char* kDescription = R"(Prints the status sgd publishes for a cell once a second
(rt/sg/<cell>/status): one line per status sample. text:
  'cell=... t=... up=... run=... host=... pid=... cycles=... overruns=...
   step_us=p50/p99/max input_errors=... frames=... lost=... sources=...
   objects=... retired=... pool=used/capacity pool_full=... stale=a,b,...
   realtime="..."'
(t: the status's wall-clock stamp, up: seconds since sgd started; names a
peer sent are shown with unprintable bytes as \xNN). json: one object a
line with the fields of sg_msgs Status_ (docs/DDS.md) and "cell"; "stamp"
in seconds, "input_errors_by_reason" and "sources" as arrays of objects,
"stale_objects" as an array of ids (invalid UTF-8 replaced by U+FFFD).
Exit status 1: DDS failed or no sample came within --timeout.)";

struct Options {
  std::string cell = dds::kDefaultCell;
  io::Format format = io::Format::kText;
  std::optional<double> timeout;
  std::optional<std::filesystem::path> dds_config;
  bool once = false;
};

// Options from argv; an exit code instead when the tool must stop here.
std::variant<Options, int> parse_options(int argc, char** argv) {
  Options o;
  cli::CommandLine line("sg status", kDescription);
  CLI::App& app = line.app();
  add_cell_option(app, o.cell);
  cli::add_format_option(app, o.format);
  app.add_flag("--once", o.once, "exit after the first sample (the transient-local one sgd keeps, if sgd runs)");
  app.add_option("--timeout", o.timeout,
                 "exit when no sample came for S seconds (default: run until SIGINT/SIGTERM); exit 1 if none came")
      ->option_text("S")
      ->check(cli::positive_number());
  add_dds_config_option(app, o.dds_config);
  if (const auto exit = line.parse(argc, argv)) return *exit;
  return o;
}

void write_status(std::ostream& out, io::Format format, const std::string& cell, const sg_msgs_msg_dds__Status_& s) {
  if (format == io::Format::kJson) {
    // The strings came from a peer: invalid UTF-8 becomes U+FFFD instead of
    // an exception, so that every line is valid JSON.
    out << status_json(cell, s).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << '\n';
    return;
  }
  std::ostringstream line;
  line << "cell=" << cell << " t=" << io::fixed_seconds_text(dds::from_stamp(s.header_.stamp_), 3) << std::fixed
       << std::setprecision(1) << " up=" << s.uptime_s_ << " run=" << s.run_id_
       << " host=" << io::printable(bounded(s.host_)) << " pid=" << s.pid_ << " cycles=" << s.cycles_
       << " overruns=" << s.overruns_ << " step_us=" << s.compute_p50_us_ << '/' << s.compute_p99_us_ << '/'
       << s.compute_max_us_ << " input_errors=" << s.input_errors_ << " frames=" << s.frames_received_
       << " lost=" << s.frames_lost_ << " sources=" << s.sources_._length << " objects=" << s.objects_
       << " retired=" << s.objects_retired_ << " pool=" << s.pool_used_ << '/' << s.pool_capacity_
       << " pool_full=" << s.pool_full_ << " stale=";
  for (std::uint32_t i = 0; i < s.stale_objects_._length; ++i) {
    line << (i ? "," : "") << io::printable(bounded(s.stale_objects_._buffer[i]));
  }
  if (s.stale_objects_._length == 0) line << '-';
  line << " realtime=\"" << io::printable(bounded(s.realtime_)) << '"';
  if (s.plugin_errors_ > 0) {
    line << " plugin_errors=" << s.plugin_errors_ << " first_plugin_error=\"" << io::printable(bounded(s.first_plugin_error_))
         << '"';
  }
  out << line.str() << '\n';
}

// Why nothing came, on stderr: the cells whose sgd does run, if another.
void say_none_came(const Options& o, const dds::Participant& participant) {
  std::string cells;
  for (const std::string& c : participant.cells_seen(std::chrono::milliseconds(500))) {
    if (c != o.cell) cells += (cells.empty() ? "" : ", ") + io::printable(c);
  }
  std::cerr << "sg status: no status of cell '" << o.cell << "' within " << *o.timeout << " s ";
  if (cells.empty()) {
    std::cerr << "(is sgd running for this cell, with the same --dds-config?)\n";
  } else {
    std::cerr << "(sgd runs for cells " << cells << " in this domain: is --cell right?)\n";
  }
}

// Prints each status sample of the cell until stopped, --once or --timeout.
int run(const Options& o) {
  const std::optional<double>& timeout = o.timeout;
  bool bad_config = false;
  Expected<dds::Participant> participant = dds::Participant::create(o.dds_config, o.cell, &bad_config);
  if (!participant) {
    std::cerr << "sg status: " << participant.error().message << '\n';
    return bad_config ? cli::kExitBadInput : cli::kExitFailure;
  }
  auto reader = participant->reader(dds::Topic::kStatus);
  if (!reader) {
    std::cerr << "sg status: " << reader.error().message << '\n';
    return cli::kExitFailure;
  }
  install_stop_handlers();
  const dds::Waiter waiter(*participant, {*reader});
  std::uint64_t printed = 0;
  auto last_sample = std::chrono::steady_clock::now();
  // One run of sgd at a time, as sg echo follows the graph: another run's
  // status is shown once the followed run's writer is gone (a restart),
  // never interleaved with it (a second sgd, which leaves within a second).
  std::uint64_t run = 0;
  dds_instance_handle_t run_writer = 0;
  std::set<std::uint64_t> others;
  while (!stop_requested()) {
    waiter.wait(std::chrono::milliseconds(100));
    bool done = false;
    dds::take_each<sg_msgs_msg_dds__Status_>(*reader, [&](const sg_msgs_msg_dds__Status_& s,
                                                         const dds_sample_info_t& info) {
      if (done) return;
      if (s.run_id_ != run) {
        if (run != 0 && dds::publication_matched(*reader, run_writer)) {
          if (others.insert(s.run_id_).second) {
            std::cerr << "sg status: warning: another sgd (pid " << s.pid_ << ") publishes the status of cell "
                      << o.cell << "; only the one shown first is followed\n";
          }
          return;
        }
        run = s.run_id_;
      }
      run_writer = info.publication_handle;
      write_status(std::cout, o.format, o.cell, s);
      ++printed;
      last_sample = std::chrono::steady_clock::now();
      if (o.once) done = true;
    });
    std::cout.flush();
    if (done) break;
    if (timeout && std::chrono::duration<double>(std::chrono::steady_clock::now() - last_sample).count() > *timeout) {
      if (printed == 0) {
        say_none_came(o, *participant);
        return cli::kExitFailure;
      }
      break;
    }
  }
  return cli::kExitOk;
}

}  // namespace

int status_main(int argc, char** argv) {
  auto options = parse_options(argc, argv);
  if (const int* exit = std::get_if<int>(&options)) return *exit;
  return run(std::get<Options>(options));
}

}  // namespace sg::tools
