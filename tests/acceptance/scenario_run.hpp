// Plays a scenario with sg-sim, evaluates it with sg eval, and checks the
// graphs it passes through: the acceptance harness. Not real-time code.
#pragma once

#include "thesis_state_sets.hpp"
#include "thesis_text.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "process.hpp"

namespace sg::test {


inline std::string to_fact(const nlohmann::json& triplet) {
  const std::string s = triplet[0], r = triplet[1], o = triplet[2];
  return s == o ? s + " " + r : s + " " + r + " " + o;
}

inline std::string show(const Graph& g) {
  std::string out;
  for (const auto& f : g) out += "  " + f + "\n";
  return out;
}

struct Evaluation {
  std::vector<std::pair<double, Graph>> graphs;  // after each change
  std::string log;
};

// The graphs a stream of JSON records passes through: whole-graph records
// ({"t", "triplets"}) set the graph, change records apply to it.
inline Evaluation graphs_of_records(const std::string& records) {
  Evaluation e;
  Graph g;
  std::istringstream lines(records);
  std::string line;
  while (std::getline(lines, line)) {
    const auto record = nlohmann::json::parse(line);
    if (record.contains("triplets")) {
      g.clear();
      for (const auto& t : record["triplets"]) g.insert(to_fact(t));
    } else {
      for (const auto& t : record["removed"]) EXPECT_EQ(g.erase(to_fact(t)), 1u) << line;
      for (const auto& t : record["added"]) EXPECT_TRUE(g.insert(to_fact(t)).second) << line;
    }
    e.graphs.emplace_back(record["t"].get<double>(), g);
    e.log += line + "\n";
  }
  return e;
}

inline std::string scenario_path(const std::string& scenario) {
  return std::string(SG_SOURCE_CONFIG_DIR) + "/scenarios/" + scenario;
}

// Plays a scenario and evaluates it; the graph after every change.
// `config`: the cell to evaluate on (default: sg eval's own, the thesis
// cell as shipped). `log`: where the pose log is kept (default: a temporary
// directory, gone on return).
inline Evaluation play(const std::string& scenario, const std::string& sim_flags = "",
                       const std::filesystem::path& config = {}, const std::filesystem::path& log = {}) {
  TempDir dir;
  const std::filesystem::path poses = log.empty() ? dir / "poses.jsonl" : log;
  const ProcessResult sim = run(bin("sg-sim") + " --scenario " + shell_quoted(scenario_path(scenario)) + " --out " +
                                shell_quoted(poses) + " " + sim_flags);
  EXPECT_EQ(sim.exit_code, 0) << sim.err;
  const std::string config_flag = config.empty() ? std::string() : " --config " + shell_quoted(config);
  const ProcessResult eval =
      run(bin("sg") + " eval" + config_flag + " --poses " + shell_quoted(poses) + " --format json");
  EXPECT_EQ(eval.exit_code, 0) << eval.err;
  EXPECT_EQ(eval.err.find("skipped"), std::string::npos) << "sg-sim writes no bad frame: " << eval.err;
  return graphs_of_records(eval.out);
}

// The states must appear in order among the graphs (others may come between).
inline void expect_passes_through(const Evaluation& e, const std::vector<Graph>& states) {
  std::size_t next = 0;
  for (const auto& [t, g] : e.graphs) {
    if (next < states.size() && g == states[next]) ++next;
  }
  if (next == states.size()) return;
  std::string graphs;
  for (const auto& [t, g] : e.graphs) graphs += "t=" + std::to_string(t) + "\n" + show(g);
  ADD_FAILURE() << "state " << next + 1 << " of " << states.size() << " never reached in order; expected:\n"
                << show(states[next]) << "graphs seen:\n"
                << graphs;
}

}  // namespace sg::test
