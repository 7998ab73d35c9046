// sg-perf as a user runs it: the JSON it prints has every field of issue 4,
// the measured cycles allocate nothing, both modes agree on the graph, bad
// arguments exit 2. A smoke test: it never asserts a time (sg-perf is a
// benchmark, and this machine is shared).

#include <gtest/gtest.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <string>

#include "process.hpp"

namespace sg::test {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

const std::string kSmallRun = " --objects 30 --moving 0.1 --cycles 300 --period-us 2000 --format json";

ProcessResult sg_perf(const std::string& args) { return run_with_timeout(bin("sg-perf") + " " + args, 120s); }

json run_json(const std::string& args) {
  const ProcessResult r = sg_perf(args);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  try {
    return json::parse(r.out);
  } catch (const json::exception& e) {
    ADD_FAILURE() << "not one JSON object: " << e.what() << "\n" << r.out;
    return json::object();
  }
}

TEST(SgPerf, PrintsEveryFieldAndAllocatesNothing) {
  const json sut = run_json("--mode incremental" + kSmallRun);
  for (const char* key : {"mode", "objects", "moving_fraction", "cycles", "period_us", "rt", "compute_us",
                          "wakeup_us", "overruns", "allocations", "minor_faults", "triplets"}) {
    EXPECT_TRUE(sut.contains(key)) << key << " missing in " << sut.dump();
  }
  for (const char* key : {"sched_fifo", "mlocked", "cpu"}) EXPECT_TRUE(sut["rt"].contains(key)) << key;
  for (const char* group : {"compute_us", "wakeup_us"}) {
    for (const char* key : {"p50", "p99", "p999", "max"}) {
      EXPECT_TRUE(sut[group].contains(key) && sut[group][key].is_number()) << group << "." << key;
    }
  }
  EXPECT_EQ(sut["mode"], "incremental");
  EXPECT_EQ(sut["objects"], 30);
  EXPECT_EQ(sut["cycles"], 300);
  EXPECT_EQ(sut["period_us"], 2000);
  EXPECT_DOUBLE_EQ(sut["moving_fraction"].get<double>(), 0.1);
  // A null here means the probe's canary was not seen: no proof at all.
  ASSERT_TRUE(sut["allocations"].is_number()) << sut["allocation_probe"];
  EXPECT_EQ(sut["allocations"], 0);
  EXPECT_GT(sut["triplets"].get<int>(), 0);
  EXPECT_EQ(sut["errors"]["plugin_errors"], 0);
  EXPECT_EQ(sut["errors"]["pool_full"], 0);
  EXPECT_EQ(sut["errors"]["rejected_samples"], 0);
  // The scene moves: some objects change each cycle, far fewer than all.
  EXPECT_GT(sut["per_cycle"]["changed_objects"].get<double>(), 0.5);
  EXPECT_LT(sut["per_cycle"]["changed_objects"].get<double>(), 15.0);
}

TEST(SgPerf, NaiveAndIncrementalAgreeOnTheGraph) {
  const json incremental = run_json("--mode incremental --seed 7" + kSmallRun);
  const json sut = run_json("--mode naive --seed 7" + kSmallRun);
  EXPECT_EQ(sut["mode"], "naive");
  EXPECT_GT(sut["triplets"].get<int>(), 0);
  EXPECT_EQ(sut["triplets"], incremental["triplets"]);
  EXPECT_EQ(sut["graph_hash"], incremental["graph_hash"]);
  // Naive re-evaluates every object every cycle.
  EXPECT_EQ(sut["per_cycle"]["changed_objects"], sut["per_cycle"]["samples"]);
  ASSERT_TRUE(sut["allocations"].is_number());
  EXPECT_EQ(sut["allocations"], 0);
}

TEST(SgPerf, TheSeedDecidesTheScene) {
  const json a = run_json("--seed 3 --rt off" + kSmallRun);
  const json b = run_json("--seed 3 --rt off" + kSmallRun);
  const json c = run_json("--seed 4 --rt off" + kSmallRun);
  EXPECT_EQ(a["graph_hash"], b["graph_hash"]);
  EXPECT_NE(a["graph_hash"], c["graph_hash"]);
}

TEST(SgPerf, TextFormatAndHelp) {
  const ProcessResult text = sg_perf("--objects 4 --cycles 50 --rt off --format text");
  EXPECT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("compute us:"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("wake-up us:"), std::string::npos) << text.out;
  const ProcessResult help = sg_perf("--help");
  EXPECT_EQ(help.exit_code, 0);
  for (const char* option : {"--objects", "--moving", "--cycles", "--warmup", "--period-us", "--mode", "--load",
                             "--format", "--samples", "--print-graph", "--rt", "--cpu", "--priority", "--seed",
                             "--noise-pos", "--noise-rot", "--cones", "--per-gripper", "--close-to", "--immediate",
                             "--frame", "--sweep", "--sweep-moving", "--out-dir", "--budget-s", "--naive-cut-s"}) {
    EXPECT_NE(help.out.find(option), std::string::npos) << option << " not in:\n" << help.out;
  }
}

TEST(SgPerf, BadArgumentsExit2) {
  for (const char* args : {"--mode fast", "--objects 0", "--objects many", "--moving 1.5", "--cycles 0",
                           "--period-us -5", "--format xml", "--rt maybe", "--frobnicate", "--objects",
                           "--priority 100", "--frame some", "--cpu 1.5", "--cpu -2", "--seed -1", "--seed 1e3",
                           "--noise-pos 0.2", "--budget-s 0.01"}) {
    const ProcessResult r = sg_perf(args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.err;
    // The tool and the option, by name.
    const std::string option = std::string(args).substr(0, std::string(args).find(' '));
    EXPECT_NE(r.err.find("sg-perf: "), std::string::npos) << args << ": " << r.err;
    EXPECT_NE(r.err.find(option), std::string::npos) << args << ": " << r.err;
  }
  const ProcessResult typo = sg_perf("--objcets 5");
  EXPECT_EQ(typo.exit_code, 2);
  EXPECT_NE(typo.err.find("did you mean '--objects'"), std::string::npos) << typo.err;
  const ProcessResult no_value = sg_perf("--cycles");
  EXPECT_EQ(no_value.exit_code, 2);
  EXPECT_NE(no_value.err.find("--cycles needs a value"), std::string::npos) << no_value.err;
  const ProcessResult both = sg_perf("--sweep --sweep-moving");
  EXPECT_EQ(both.exit_code, 2);
  EXPECT_NE(both.err.find("--sweep excludes --sweep-moving"), std::string::npos) << both.err;
  const ProcessResult range = sg_perf("--moving 1.5");
  EXPECT_NE(range.err.find("--moving: must be a number in [0, 1], not '1.5'"), std::string::npos) << range.err;
}

}  // namespace
}  // namespace sg::test
