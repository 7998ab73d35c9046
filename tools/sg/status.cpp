// sg status: prints sgd's status of a cell (rt/sg/status, once a second):
// cycles, overruns, step() time, input errors, pool use, stale objects and
// what the real-time set-up obtained — what an operator looks at first when
// a cell misbehaves, and what a test on another host reads.

#include <chrono>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <variant>

#include <nlohmann/json.hpp>

#include "sg/io/cli.hpp"
#include "sg/io/command_line.hpp"
#include "sg/dds/options.hpp"
#include "sg/dds/dds_edge.hpp"
#include "sg/io/graph_format.hpp"
#include "sg/dds/pose_publisher.hpp"

namespace sg::tools {
namespace {

constexpr const char* kDescription = R"(Prints the status sgd publishes for a cell once a second (rt/sg/status):
one line per status sample. text:
  'cell=... t=... cycles=... overruns=... step_us=p50/p99/max
   input_errors=... frames=... pool=used/capacity pool_full=...
   stale=a,b,... realtime="..."'
json: one object a line with the fields of sg_msgs Status_ (docs/DDS.md),
"stale_objects" as an array of ids.
Exit status 1: DDS failed or no sample came within --timeout.)";

struct Options {
  std::string cell = "thesis_cell";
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

void write_status(std::ostream& out, io::Format format, const sg_msgs_msg_dds__Status_& s) {
  if (format == io::Format::kJson) {
    nlohmann::json j = {{"cell", s.cell},
                        {"stamp", s.stamp},
                        {"cycles", s.cycles},
                        {"overruns", s.overruns},
                        {"period_us", s.period_us},
                        {"compute_p50_us", s.compute_p50_us},
                        {"compute_p99_us", s.compute_p99_us},
                        {"compute_max_us", s.compute_max_us},
                        {"input_errors", s.input_errors},
                        {"frames_received", s.frames_received},
                        {"frames_dropped", s.frames_dropped},
                        {"changes_dropped", s.changes_dropped},
                        {"objects", s.objects},
                        {"pool_used", s.pool_used},
                        {"pool_capacity", s.pool_capacity},
                        {"pool_full", s.pool_full},
                        {"realtime", s.realtime}};
    nlohmann::json stale = nlohmann::json::array();
    for (std::uint32_t i = 0; i < s.stale_objects._length; ++i) stale.push_back(s.stale_objects._buffer[i]);
    j["stale_objects"] = std::move(stale);
    out << j.dump() << '\n';
    return;
  }
  std::ostringstream line;
  line << std::fixed << std::setprecision(3) << "cell=" << s.cell << " t=" << s.stamp << " cycles=" << s.cycles
       << " overruns=" << s.overruns << std::setprecision(1) << " step_us=" << s.compute_p50_us << '/'
       << s.compute_p99_us << '/' << s.compute_max_us << " input_errors=" << s.input_errors
       << " frames=" << s.frames_received << " objects=" << s.objects << " pool=" << s.pool_used << '/'
       << s.pool_capacity << " pool_full=" << s.pool_full << " stale=";
  for (std::uint32_t i = 0; i < s.stale_objects._length; ++i) line << (i ? "," : "") << s.stale_objects._buffer[i];
  if (s.stale_objects._length == 0) line << '-';
  line << " realtime=\"" << s.realtime << '"';
  out << line.str() << '\n';
}

// Prints each status sample of the cell until stopped, --once or --timeout.
int run(const Options& o) {
  const std::string& cell = o.cell;
  const std::optional<double>& timeout = o.timeout;
  Expected<dds::Participant> participant = dds::Participant::create(o.dds_config);
  if (!participant) {
    std::cerr << "sg status: " << participant.error().message << '\n';
    return cli::kExitFailure;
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
  while (!stop_requested()) {
    waiter.wait(std::chrono::milliseconds(100));
    bool done = false;
    dds::take_each<sg_msgs_msg_dds__Status_>(*reader, [&](const sg_msgs_msg_dds__Status_& s) {
      if (done || cell != s.cell) return;
      write_status(std::cout, o.format, s);
      ++printed;
      last_sample = std::chrono::steady_clock::now();
      if (o.once) done = true;
    });
    std::cout.flush();
    if (done) break;
    if (timeout && std::chrono::duration<double>(std::chrono::steady_clock::now() - last_sample).count() > *timeout) {
      if (printed == 0) {
        std::cerr << "sg status: no status of cell '" << cell << "' within " << *timeout
                  << " s (is sgd running for this cell, with the same --dds-config?)\n";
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
