// sg watch: waits until a condition holds in a live cell: sg::Client's
// wait_for (docs/CLIENT.md) — a check (/sg/<cell>/check); if the condition
// does not hold yet, a watch (/sg/<cell>/watch) followed on the cell's
// conditions topic (rt/sg/<cell>/conditions) until it flips to true, then
// removed (docs/DDS.md "Conditions and watches").

#include <algorithm>
#include <chrono>
#include <iostream>
#include <optional>
#include <string>
#include <variant>

#include "sg/client.hpp"
#include "sg/dds/dds_edge.hpp"
#include "sg/dds/options.hpp"
#include "sg/dds/pose_publisher.hpp"
#include "sg/io/cli.hpp"
#include "sg/io/command_line.hpp"
#include "sg/number_text.hpp"

namespace sg::tools {
namespace {

constexpr const char* kDescription = R"txt(Waits until CONDITION (the condition language, docs/CONDITIONS.md) holds in
the live graph of CELL, as sgd answers it: first a check (/sg/<cell>/check);
if it does not hold, a watch (/sg/<cell>/watch) whose flips sgd publishes on
rt/sg/<cell>/conditions. When it holds, prints the event and the answer (the
bindings) and exits 0. At --timeout, prints why it does not hold (what is
missing, what is present that must not be) and exits 1.
  sg watch thesis_cell "on_top_of(cube_3, cube_2), open(gripper_1)" --timeout 30
Exit status: 0 it holds; 1 --timeout passed, no sgd serves the cell, the
watch list is full, or DDS failed; 2 bad arguments, a bad DDS config, or a
condition sgd cannot parse (said with its column and a caret).)txt";

struct Options {
  std::string cell;
  std::string condition;
  std::optional<double> timeout;
  std::optional<std::filesystem::path> dds_config;
};

std::variant<Options, int> parse_options(int argc, char** argv) {
  Options o;
  cli::CommandLine line("sg watch", kDescription);
  CLI::App& app = line.app();
  app.add_option("CELL", o.cell, "the cell's name on DDS (sgd's --cell)")
      ->required()
      ->check([](const std::string& c) { return check_cell_name(c); });
  app.add_option("CONDITION", o.condition, "the condition, in quotes")->required();
  app.add_option("--timeout", o.timeout, "give up after S seconds (exit 1); default: wait until stopped")
      ->option_text("S")
      ->check(cli::positive_number());
  add_dds_config_option(app, o.dds_config);
  if (const auto exit = line.parse(argc, argv)) return *exit;
  return o;
}

void print_answer(const Options& o, const Answer& r) {
  std::cout << o.condition << "\nevent " << r.event_number << ": " << r.explanation << '\n';
}

int run(const Options& o) {
  try {
    Client client(o.cell, o.dds_config);
    install_stop_handlers();
    const auto start = std::chrono::steady_clock::now();
    const auto timeout = o.timeout ? std::chrono::duration_cast<std::chrono::milliseconds>(
                                         std::chrono::duration<double>(*o.timeout))
                                   : Client::kForever;
    if (!client.wait_for_service(std::min<std::chrono::milliseconds>(timeout, std::chrono::seconds(10)))) {
      std::cerr << "sg watch: no sgd serves cell " << o.cell << " (no "
                << dds::ros_topic_name(dds::Topic::kCheckRequest, o.cell) << " service came within "
                << number_text(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count())
                << " s; is sgd running for this cell, with the same --dds-config?)\n";
      return cli::kExitFailure;
    }
    const auto spent = std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - start);
    const Answer r = client.wait_for(o.condition, o.timeout ? std::max(timeout - spent, std::chrono::milliseconds(0))
                                                            : Client::kForever,
                                     [] { return !stop_requested(); });
    if (!r.understood) {
      std::cerr << "sg watch: " << r.error << '\n';
      return r.error.rfind("sgd is busy", 0) == 0 ? cli::kExitFailure : cli::kExitBadInput;
    }
    print_answer(o, r);
    if (r.holds) return cli::kExitOk;
    std::cerr << "sg watch: " << (stop_requested() ? "stopped" : "timed out") << "; the condition did not hold\n";
    return cli::kExitFailure;
  } catch (const ClientError& e) {
    std::cerr << "sg watch: " << e.what() << '\n';
    return e.bad_config() ? cli::kExitBadInput : cli::kExitFailure;
  }
}

}  // namespace

int watch_main(int argc, char** argv) {
  auto options = parse_options(argc, argv);
  if (const int* exit = std::get_if<int>(&options)) return *exit;
  return run(std::get<Options>(options));
}

}  // namespace sg::tools
