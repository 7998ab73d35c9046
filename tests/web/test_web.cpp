// sg web in a real browser (docs/VIEW.md): sgd serves the thesis cell with
// a watch, sg web serves its page, headless Chromium (driven by
// puppeteer-core, tests/web/node/page_test.mjs) shows it while sg-sim plays
// the stacking scene. The page must draw the seven states in order, hold
// every event in its timeline (and filter it), turn the watch from not held
// (with sgd's reason) to held, say when sgd goes away and recover when it
// is back; the JSON endpoints must agree with the page. Screenshots of the
// states are kept as artefacts.

#include <gtest/gtest.h>
#include <httplib.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "process.hpp"
#include "scenario_run.hpp"
#include "thesis_state_sets.hpp"

namespace sg::test {
namespace {

using namespace std::chrono_literals;

const std::filesystem::path kSourceDir = SG_SOURCE_DIR;
const std::filesystem::path kDds = kSourceDir / "config/dds/loopback.xml";
const std::filesystem::path kNodeDir = kSourceDir / "tests/web/node";

std::string sgd_command(const std::string& cell, const std::filesystem::path& actions) {
  return bin("sgd") + " --cell " + cell + " --dds-config " + shell_quoted(kDds) + " --actions " + shell_quoted(actions);
}

// GET path from sg web, as JSON (null when it does not answer 200).
nlohmann::json get_json(int port, const std::string& path) {
  httplib::Client client("127.0.0.1", port);
  client.set_read_timeout(5, 0);
  const auto res = client.Get(path.c_str());
  if (!res || res->status != 200) return nullptr;
  return nlohmann::json::parse(res->body, nullptr, false);
}

TEST(WebPage, ShowsTheStackingSceneLiveInAHeadlessBrowser) {
  ASSERT_EQ(run("node --version").exit_code, 0) << "Node.js is missing: scripts/install-deps installs it";
  ASSERT_TRUE(std::filesystem::exists(kNodeDir / "node_modules/puppeteer-core/package.json"))
      << "run `npm ci` in " << kNodeDir << " (scripts/install-deps does)";
  ASSERT_TRUE(std::filesystem::exists("/usr/bin/chromium")) << "Debian's chromium is missing (scripts/install-deps)";
  TempDir dir;
  const std::filesystem::path artefacts = SG_WEB_ARTEFACTS;
  std::filesystem::create_directories(artefacts);
  // The thesis cell's actions, and a watch.
  const std::filesystem::path actions = dir / "actions.toml";
  {
    std::ifstream in(kSourceDir / "config/thesis_actions.toml");
    std::ofstream out(actions);
    out << in.rdbuf() << "\n[[watch]]\nname = \"cube_1_on_cube_2\"\ncondition = \"on_top_of(cube_1, cube_2)\"\n";
  }
  const std::string cell = "web_" + std::to_string(getpid());
  auto sgd = std::make_unique<Background>(sgd_command(cell, actions));
  Background web(bin("sg") + " web --cell " + cell + " --listen 127.0.0.1:0 --dds-config " + shell_quoted(kDds));
  std::string url;
  ASSERT_TRUE(eventually([&] {
    const std::string out = web.out();
    const std::size_t at = out.find("http://");
    if (at == std::string::npos || out.find('\n', at) == std::string::npos) return false;
    url = out.substr(at, out.find('\n', at) - at);
    return true;
  }, 20s)) << web.err();
  EXPECT_EQ(web.out().rfind("sg web: serving cell " + cell + " at http://127.0.0.1:", 0), 0u) << web.out();
  const int port = std::stoi(url.substr(url.rfind(':') + 1));
  ASSERT_TRUE(eventually([&] { return get_json(port, "/cell/" + cell + "/api/connection").value("connected", false); }, 20s))
      << "sgd's status did not reach sg web\n" << web.err() << sgd->err();

  Background page("node " + shell_quoted(kNodeDir / "page_test.mjs") + " " + shell_quoted(url) + " " + shell_quoted(dir.path()));
  ASSERT_TRUE(eventually([&] { return page.out().find("ready") != std::string::npos; }, 30s)) << page.err();

  // The page draws each state once sg web has laid it out (a Graphviz run
  // per graph); a state shorter than that is drawn over by the next, as an
  // operator would not see it either. Under a sanitizer sg web lays out
  // several times slower: the scene is played at half the speed, so that
  // its shortest states (1.1 s of scene time: 275 ms at 4x, which an ASan
  // build on a loaded machine has missed) outlast a layout.
#ifdef SG_SANITIZED
  const char* const speed = "2";
#else
  const char* const speed = "4";
#endif
  const ProcessResult sim = run(bin("sg-sim") + " --scenario " + shell_quoted(scenario_path("thesis_test1_stacking.toml")) +
                                " --publish --cell " + cell + " --speed " + speed + " --dds-config " + shell_quoted(kDds));
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  ASSERT_TRUE(eventually([&] {
    const nlohmann::json g = get_json(port, "/cell/" + cell + "/api/graph");
    Graph facts;
    for (const auto& t : g["triplets"]) facts.insert(to_fact(t));
    return facts == kTest1.back();
  }, 10s)) << "sg web's graph is not state 7";
  std::this_thread::sleep_for(1s);  // the page draws it
  const nlohmann::json events = get_json(port, "/cell/" + cell + "/api/events");
  const nlohmann::json cone_events = get_json(port, "/cell/" + cell + "/api/events?object=cone_1");

  // sgd goes away: the page says so; it comes back: the page follows it.
  sgd->signal(SIGTERM);
  EXPECT_EQ(sgd->wait_exit(5s), 0) << sgd->err();
  EXPECT_TRUE(eventually([&] { return !get_json(port, "/cell/" + cell + "/api/connection").value("connected", true); }, 10s));
  std::this_thread::sleep_for(500ms);
  sgd = std::make_unique<Background>(sgd_command(cell, actions));
  EXPECT_TRUE(eventually([&] { return get_json(port, "/cell/" + cell + "/api/connection").value("connected", false); }, 20s));
  std::this_thread::sleep_for(1s);

  std::ofstream(dir / "stop") << "";
  ASSERT_EQ(page.wait_exit(30s), 0) << page.out() << page.err();
  // Its last line: what it recorded.
  std::string line, last;
  std::istringstream lines(page.out());
  while (std::getline(lines, line)) {
    if (!line.empty() && line.front() == '{') last = line;
  }
  const nlohmann::json r = nlohmann::json::parse(last, nullptr, false);
  ASSERT_TRUE(r.is_object()) << page.out();
  EXPECT_TRUE(r["errors"].empty()) << r["errors"].dump();

  // The seven states, in order, as the page drew them.
  Evaluation drawn;
  for (const auto& s : r["shown"]) {
    Graph g;
    for (const auto& f : s["facts"]) g.insert(f.get<std::string>());
    drawn.graphs.emplace_back(s["drawnAt"].get<double>() / 1000.0, g);
  }
  expect_passes_through(drawn, kTest1);
  EXPECT_GE(r["screenshots"].get<int>(), 7);
  // Each picture: a box per object, the tower as one stack once there is
  // one, what the last event changed highlighted.
  int most_nodes = 0, most_stacks = 0, highlighted = 0;
  for (const auto& d : r["drawings"]) {
    most_nodes = std::max(most_nodes, d["nodes"].get<int>());
    most_stacks = std::max(most_stacks, d["stacks"].get<int>());
    if (d["event"].get<int>() > 1 && d["highlighted"].get<int>() > 0) ++highlighted;
  }
  EXPECT_EQ(most_nodes, 4) << r["drawings"].dump();
  EXPECT_EQ(most_stacks, 1) << r["drawings"].dump();
  EXPECT_GE(highlighted, 6) << r["drawings"].dump();

  // The timeline holds every event of the first run, newest first, and the
  // new run's after it; filtered by cone_1 it holds those sg web's JSON says.
  std::vector<int> first_run;
  for (const auto& e : events["events"]) first_run.push_back(e["event_number"].get<int>());
  ASSERT_FALSE(first_run.empty());
  for (std::size_t i = 0; i < first_run.size(); ++i) EXPECT_EQ(first_run[i], static_cast<int>(i) + 1);
  std::vector<int> rows = r["timeline"].get<std::vector<int>>();
  ASSERT_GE(rows.size(), first_run.size());
  const std::vector<int> oldest(rows.end() - static_cast<std::ptrdiff_t>(first_run.size()), rows.end());
  EXPECT_EQ(std::vector<int>(oldest.rbegin(), oldest.rend()), first_run);
  std::vector<int> cone;
  for (const auto& e : cone_events["events"]) cone.push_back(e["event_number"].get<int>());
  std::vector<int> filtered = r["filtered"].get<std::vector<int>>();
  std::reverse(filtered.begin(), filtered.end());
  EXPECT_FALSE(cone.empty());
  EXPECT_EQ(std::vector<int>(filtered.begin(), filtered.begin() + static_cast<std::ptrdiff_t>(std::min(filtered.size(), cone.size()))), cone);

  // The watch: not held first, with sgd's reason; then held.
  bool not_held_with_reason = false, held_after = false;
  for (const auto& c : r["conditions"]) {
    if (c["name"] != "cube_1_on_cube_2") continue;
    if (!c["holds"].get<bool>() && c["explanation"].get<std::string>().find("missing: on_top_of(cube_1, cube_2)") != std::string::npos) {
      not_held_with_reason = true;
    }
    if (c["holds"].get<bool>() && not_held_with_reason) held_after = true;
  }
  EXPECT_TRUE(not_held_with_reason) << r["conditions"].dump();
  EXPECT_TRUE(held_after) << r["conditions"].dump();

  // sgd gone: said; back: the banner went away again.
  bool gone_said = false, back = false;
  for (const auto& b : r["banners"]) {
    if (b["shown"].get<bool>() && b["text"].get<std::string>().find("sgd is not answering for cell " + cell) != std::string::npos) {
      gone_said = true;
    }
    if (gone_said && !b["shown"].get<bool>()) back = true;
  }
  EXPECT_TRUE(gone_said) << r["banners"].dump();
  EXPECT_TRUE(back) << r["banners"].dump();

  // The artefacts, and the figures for docs/VIEW.md.
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    if (entry.path().extension() == ".png") {
      std::filesystem::copy_file(entry.path(), artefacts / entry.path().filename(),
                                 std::filesystem::copy_options::overwrite_existing);
    }
  }
  std::cout << "sg web page: " << r["bytes"] << " bytes loaded (" << r["requests"].size() << " requests), first graph "
            << r["firstGraphMs"] << " ms after navigation (load " << r["loadMs"] << " ms); " << r["screenshots"]
            << " screenshots in " << artefacts << "\n";
  sgd->signal(SIGTERM);
  EXPECT_EQ(sgd->wait_exit(5s), 0);
  web.signal(SIGTERM);
  EXPECT_EQ(web.wait_exit(5s), 0) << web.err();
}

TEST(WebPage, BadArgumentsAndAPortInUse) {
  EXPECT_EQ(run(bin("sg") + " web --listen nowhere").exit_code, 2);
  EXPECT_EQ(run(bin("sg") + " web --listen 127.0.0.1:99999").exit_code, 2);
  EXPECT_EQ(run(bin("sg") + " web --cell 7cell").exit_code, 2);
  EXPECT_EQ(run(bin("sg") + " web --help").exit_code, 0);
  // A port taken: said, exit 1.
  httplib::Server taken;
  const int port = taken.bind_to_any_port("127.0.0.1");
  ASSERT_GT(port, 0);
  const ProcessResult r = run(bin("sg") + " web --listen 127.0.0.1:" + std::to_string(port) + " --dds-config " +
                              shell_quoted(kDds));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("cannot listen on 127.0.0.1:" + std::to_string(port)), std::string::npos) << r.err;
}

}  // namespace
}  // namespace sg::test
