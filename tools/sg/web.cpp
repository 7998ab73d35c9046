// sg web: a live view of one or more cells in the browser (docs/VIEW.md):
// the graph as Graphviz draws it, redrawn on every event and pushed to the
// page as server-sent events; the event timeline; the watched conditions,
// with why each one not held does not hold; sgd's status; and plain JSON
// endpoints of each. HTTP by cpp-httplib (Debian's libcpp-httplib-dev). It
// only reads the cell's topics and asks sgd's check service: it holds no
// write access to the cell.

#include <csignal>
#include <httplib.h>

#include <cerrno>
#include <chrono>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <system_error>
#include <thread>
#include <variant>
#include <vector>

#include "graph_dot.hpp"
#include "sg/dds/options.hpp"
#include "sg/dds/pose_publisher.hpp"
#include "sg/io/cli.hpp"
#include "sg/io/command_line.hpp"
#include "web_cell.hpp"

namespace sg::tools {

struct EmbeddedFile {
  const char* name;
  const unsigned char* data;
  std::size_t size;
};
extern const EmbeddedFile kEmbeddedFiles[];
extern const std::size_t kEmbeddedFileCount;

namespace {

constexpr const char* kDescription = R"(Serves a live view of CELL in the browser: the scene graph as Graphviz draws
it (as sg dot does; objects a stack relation joins drawn in one box, what
changed last highlighted), redrawn on every event and pushed to the page
(server-sent events); the event timeline (scrollable, filtered by object or
relation); the watched conditions, held or not, and why not as sgd answers
it; sgd's status (step() p50/p99/max, overruns, input errors, stale and
retired objects, sources). Each has a plain JSON endpoint for scripts:
  /cell/CELL/                  the page
  /cell/CELL/api/graph         {event_number, t, triplets, changed, ...} (?svg=1: with the SVG)
  /cell/CELL/api/graph.svg     the picture
  /cell/CELL/api/events        ?since=SEQ&limit=N&object=ID&relation=NAME
  /cell/CELL/api/conditions    the watches
  /cell/CELL/api/status        sgd's last status, with its age
  /cell/CELL/api/connection    whether sgd is there
  /cell/CELL/api/stream        the page's stream (text/event-stream)
  /api/cells                   the cells served
The first line on stdout says where it listens. It binds to loopback unless
--listen says otherwise, serves GET only, and writes nothing to the cell.
When sgd goes away (no status for 3 s) the page says so, and follows sgd
again when it is back. Exit 0 when stopped (SIGINT, SIGTERM), 1 when it
cannot listen or DDS fails, 2 on bad arguments or a DDS config Cyclone
refuses.)";

struct Options {
  std::vector<std::string> cells;
  std::string listen = "127.0.0.1:8080";
  std::string stack_relation = "on_top_of";
  std::size_t timeline = 10000;
  std::optional<std::filesystem::path> dds_config;
  std::string host;
  int port = 0;
};

// "HOST:PORT" or "[V6]:PORT" into host and port, or why not.
std::string split_listen(const std::string& text, std::string& host, int& port) {
  const std::size_t colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size()) {
    return "needs HOST:PORT (127.0.0.1:8080; port 0: any free one), not '" + text + "'";
  }
  host = text.substr(0, colon);
  if (host.front() == '[' && host.back() == ']') host = host.substr(1, host.size() - 2);
  const std::string p = text.substr(colon + 1);
  if (p.find_first_not_of("0123456789") != std::string::npos || p.size() > 5 || std::stoi(p) > 65535) {
    return "the port must be a number from 0 to 65535, not '" + p + "'";
  }
  port = std::stoi(p);
  return "";
}

std::variant<Options, int> parse_options(int argc, char** argv) {
  Options o;
  cli::CommandLine line("sg web", kDescription);
  CLI::App& app = line.app();
  app.add_option("--cell", o.cells, "a cell to serve (sgd's --cell); again for more;\ndefault: thesis_cell")
      ->option_text("NAME ...")
      ->check([](const std::string& c) { return check_cell_name(c); });
  app.add_option("--listen", o.listen, "where to listen, HOST:PORT (port 0: any free one);\ndefault: 127.0.0.1:8080")
      ->option_text("HOST:PORT");
  app.add_option("--stack-relation", o.stack_relation,
                 "the relation whose objects are drawn as one stack;\n'' for none; default: on_top_of")
      ->option_text("NAME");
  app.add_option("--timeline", o.timeline, "events kept per cell for the timeline; default: 10000")
      ->option_text("N")
      ->check(CLI::Range(std::size_t{1}, std::size_t{10'000'000}));
  add_dds_config_option(app, o.dds_config);
  if (const auto exit = line.parse(argc, argv)) return *exit;
  if (o.cells.empty()) o.cells.push_back(dds::kDefaultCell);
  if (const std::string why = split_listen(o.listen, o.host, o.port); !why.empty()) {
    return line.usage_error("--listen: " + why);
  }
  return o;
}

const EmbeddedFile* asset(const std::string& name) {
  for (std::size_t i = 0; i < kEmbeddedFileCount; ++i) {
    if (name == kEmbeddedFiles[i].name) return &kEmbeddedFiles[i];
  }
  return nullptr;
}

void serve_asset(httplib::Response& res, const std::string& name, const char* type) {
  const EmbeddedFile* f = asset(name);
  if (f == nullptr) {
    res.status = 404;
    return;
  }
  res.set_header("Cache-Control", "no-cache");
  res.set_content(reinterpret_cast<const char*>(f->data), f->size, type);
}

void serve_json(httplib::Response& res, const nlohmann::json& j) {
  res.set_header("Cache-Control", "no-store");
  res.set_content(j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace), "application/json");
}

bool is_loopback(const std::string& host) {
  return host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

std::uint64_t number_param(const httplib::Request& req, const char* name, std::uint64_t fallback) {
  if (!req.has_param(name)) return fallback;
  const std::string v = req.get_param_value(name);
  if (v.empty() || v.size() > 19 || v.find_first_not_of("0123456789") != std::string::npos) return fallback;
  return std::stoull(v);
}

int run(const Options& o) {
  // A browser that goes away mid-write, or Graphviz that exits early, must
  // not end the server: the write fails instead.
  if (std::signal(SIGPIPE, SIG_IGN) == SIG_ERR) {
    std::cerr << "sg web: cannot ignore SIGPIPE: " << std::generic_category().message(errno) << '\n';
    return cli::kExitFailure;
  }
  const ProgramRun probe = run_program({"dot", "-V"});
  if (probe.spawn_error != 0 || probe.exit_code != 0) {
    std::cerr << "sg web: warning: Graphviz's 'dot' program cannot be run; the page shows no picture (Debian: "
                 "apt-get install graphviz)\n";
  }
  std::map<std::string, std::unique_ptr<WebCell>> cells;
  for (const std::string& name : o.cells) {
    auto cell = std::make_unique<WebCell>(WebCellOptions{name, o.dds_config, o.stack_relation, o.timeline});
    std::string why;
    if (!cell->start(why)) {
      std::cerr << "sg web: cell " << name << ": " << why << '\n';
      return cli::kExitFailure;
    }
    cells.emplace(name, std::move(cell));
  }
  const auto find = [&](const httplib::Request& req) -> WebCell* {
    const auto it = cells.find(req.matches[1]);
    return it == cells.end() ? nullptr : it->second.get();
  };

  httplib::Server server;
  std::atomic<bool> stopping{false};
  server.Get("/", [&](const httplib::Request&, httplib::Response& res) {
    if (cells.size() == 1) {
      res.set_redirect("/cell/" + cells.begin()->first + "/");
      return;
    }
    std::string page = "<!doctype html><meta charset=utf-8><title>sg web</title><h1>Cells</h1><ul>";
    for (const auto& [name, cell] : cells) page += "<li><a href=\"/cell/" + name + "/\">" + name + "</a></li>";
    res.set_content(page + "</ul>", "text/html; charset=utf-8");
  });
  server.Get("/api/cells", [&](const httplib::Request&, httplib::Response& res) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& [name, cell] : cells) list.push_back(name);
    serve_json(res, list);
  });
  server.Get("/static/app.js", [](const httplib::Request&, httplib::Response& res) {
    serve_asset(res, "app.js", "text/javascript; charset=utf-8");
  });
  server.Get("/static/style.css", [](const httplib::Request&, httplib::Response& res) {
    serve_asset(res, "style.css", "text/css; charset=utf-8");
  });
  const std::string cell_path = R"(/cell/([A-Za-z_][A-Za-z0-9_]*))";
  server.Get(cell_path, [&](const httplib::Request& req, httplib::Response& res) {
    if (find(req) == nullptr) {
      res.status = 404;
      return;
    }
    res.set_redirect("/cell/" + std::string(req.matches[1]) + "/");
  });
  server.Get(cell_path + "/", [&](const httplib::Request& req, httplib::Response& res) {
    if (find(req) == nullptr) {
      res.status = 404;
      res.set_content("sg web: no cell " + std::string(req.matches[1]) + " here\n", "text/plain");
      return;
    }
    serve_asset(res, "index.html", "text/html; charset=utf-8");
  });
  const auto api = [&](const std::string& leaf, auto handler) {
    server.Get(cell_path + "/api/" + leaf, [&, handler](const httplib::Request& req, httplib::Response& res) {
      WebCell* cell = find(req);
      if (cell == nullptr) {
        res.status = 404;
        serve_json(res, {{"error", "no cell " + std::string(req.matches[1]) + " here"}});
        return;
      }
      handler(*cell, req, res);
    });
  };
  api("graph", [](WebCell& c, const httplib::Request& req, httplib::Response& res) {
    serve_json(res, c.graph_json(req.has_param("svg") && req.get_param_value("svg") != "0"));
  });
  api("graph\\.svg", [](WebCell& c, const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    res.set_content(c.svg(), "image/svg+xml");
  });
  api("events", [](WebCell& c, const httplib::Request& req, httplib::Response& res) {
    serve_json(res, c.events_json(number_param(req, "since", 0), number_param(req, "limit", 1000),
                                  req.get_param_value("object"), req.get_param_value("relation")));
  });
  api("conditions", [](WebCell& c, const httplib::Request&, httplib::Response& res) { serve_json(res, c.conditions_json()); });
  api("status", [](WebCell& c, const httplib::Request&, httplib::Response& res) { serve_json(res, c.status_json()); });
  api("connection", [](WebCell& c, const httplib::Request&, httplib::Response& res) { serve_json(res, c.connection_json()); });
  api("stream", [&stopping](WebCell& c, const httplib::Request&, httplib::Response& res) {
    struct Sent {
      bool first = true;
      std::uint64_t version = 0, events_after = 0;
    };
    auto sent = std::make_shared<Sent>();
    res.set_header("Cache-Control", "no-store");
    res.set_chunked_content_provider("text/event-stream", [&c, &stopping, sent](std::size_t, httplib::DataSink& sink) {
      if (!sent->first) c.wait_for_change(sent->version, std::chrono::milliseconds(1000));
      if (stopping) return false;  // the server stops (within the 1 s wait)
      nlohmann::json update;
      const std::uint64_t at = c.update_json(sent->first ? 0 : sent->version, sent->events_after, update);
      std::string message;
      if (!sent->first && at == sent->version) {
        message = ": still here\n\n";  // keeps proxies and the browser from timing out
      } else {
        message = "data: " + update.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n\n";
        sent->version = at;
        sent->first = false;
      }
      return sink.write(message.data(), message.size());
    });
  });

  // SO_REUSEADDR only: cpp-httplib sets SO_REUSEPORT by default, with
  // which a second sg web on a port in use would bind too and share its
  // connections, silently.
  server.set_socket_options([](socket_t sock) {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  int port = o.port;
  if (o.port == 0) {
    port = server.bind_to_any_port(o.host);
  } else if (!server.bind_to_port(o.host, o.port)) {
    port = -1;
  }
  if (port <= 0) {
    std::cerr << "sg web: cannot listen on " << o.listen << " (in use, or not an address of this machine)\n";
    return cli::kExitFailure;
  }
  const std::string host = o.host.find(':') != std::string::npos ? "[" + o.host + "]" : o.host;
  std::cout << "sg web: serving " << (cells.size() == 1 ? "cell " : "cells ");
  std::string sep;
  for (const auto& [name, cell] : cells) {
    std::cout << sep << name << " at http://" << host << ':' << port << "/cell/" << name << '/';
    sep = ", ";
  }
  std::cout << std::endl;
  if (!is_loopback(o.host)) {
    std::cerr << "sg web: warning: listening on " << o.host
              << ", not loopback: whoever reaches this machine can see the cell (read only)\n";
  }
  install_stop_handlers();
  std::thread listener([&] { server.listen_after_bind(); });
  while (!stop_requested()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  stopping = true;
  server.stop();
  listener.join();
  for (auto& [name, cell] : cells) cell->stop();
  std::cerr << "sg web: stopped\n";
  return cli::kExitOk;
}

}  // namespace

int web_main(int argc, char** argv) {
  auto options = parse_options(argc, argv);
  if (const int* exit = std::get_if<int>(&options)) return *exit;
  return run(std::get<Options>(options));
}

}  // namespace sg::tools
