#include "sg/io/command_line.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <iostream>
#include <string_view>
#include <utility>

#include "sg/number_text.hpp"
#include "sg/suggest.hpp"

namespace sg::cli {
namespace {

// Every long and short name of the options of `app` and of its parents, for
// "did you mean".
std::vector<std::string> option_names(const CLI::App& app) {
  std::vector<std::string> names;
  for (const CLI::App* a = &app; a != nullptr; a = a->get_parent()) {
    for (const CLI::Option* o : a->get_options()) {
      for (const std::string& n : o->get_lnames()) names.push_back("--" + n);
      for (const std::string& n : o->get_snames()) names.push_back("-" + n);
    }
  }
  return names;
}

// The subcommand that was being parsed when CLI11 stopped (the deepest one
// selected), else `app`.
const CLI::App& innermost(const CLI::App& app) {
  const CLI::App* at = &app;
  while (true) {
    const auto selected = at->get_subcommands();
    if (selected.empty()) return *at;
    at = selected.back();
  }
}

// CLI11's wording for the errors a user meets most, in the words every sg
// tool uses (the rest, CLI11's own message, already names the option).
std::string reworded(const CLI::ParseError& e) {
  std::string what = e.what();
  const std::string_view name_end = ": ";
  const auto colon = what.find(name_end);
  const std::string name = colon == std::string::npos ? "" : what.substr(0, colon);
  if (dynamic_cast<const CLI::ArgumentMismatch*>(&e) != nullptr && what.find(" missing") != std::string::npos &&
      !name.empty()) {
    return name + " needs a value";
  }
  if (dynamic_cast<const CLI::ConversionError*>(&e) != nullptr) {
    // "Could not convert: --timeout = soon"
    constexpr std::string_view prefix = "Could not convert: ";
    if (what.rfind(prefix, 0) == 0) {
      const std::string rest = what.substr(prefix.size());
      const auto eq = rest.find(" = ");
      if (eq != std::string::npos) {
        return rest.substr(0, eq) + ": '" + rest.substr(eq + 3) + "' is not a value it takes";
      }
    }
  }
  return what;
}

bool finite_text(const std::string& text, double& v) {
  const std::optional<double> parsed = parse_number(text);
  if (!parsed) return false;
  v = *parsed;
  return true;
}

// A validator of finite numbers that `accept`, named `name`, saying `wanted`.
template <typename Accept>
CLI::Validator number_validator(Accept accept, const std::string& name, const std::string& wanted) {
  return CLI::Validator(
      [accept, wanted](const std::string& text) {
        double x = 0;
        return finite_text(text, x) && accept(x) ? std::string() : "must be " + wanted + ", not '" + text + "'";
      },
      name);
}

}  // namespace

CommandLine::CommandLine(std::string tool, std::string description)
    : tool_(std::move(tool)), app_(std::move(description), tool_) {
  app_.allow_extras();  // unknown arguments are reported by parse(), with a suggestion
  app_.footer("Exit status: 0 success, 1 the run failed, 2 a bad command line, config or input file.");
  app_.get_formatter()->column_width(32);
}

std::optional<int> CommandLine::parse(int argc, const char* const* argv) {
  try {
    app_.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::cout << app_.help();
    return kExitOk;
  } catch (const CLI::CallForAllHelp&) {
    std::cout << app_.help("", CLI::AppFormatMode::All);
    return kExitOk;
  } catch (const CLI::ParseError& e) {
    // An unknown argument first: "--conect" (or "--pose x" for "--poses x")
    // explains the "--connect is required" that follows from it.
    if (const std::optional<int> exit = report_all_extras()) return exit;
    return usage_error(reworded(e));
  }
  return report_all_extras();
}

std::optional<int> CommandLine::report_all_extras() const {
  for (const CLI::App* at = &innermost(app_); at != nullptr; at = at->get_parent()) {
    if (const std::optional<int> exit = report_extras(*at)) return exit;
  }
  return std::nullopt;
}

std::optional<int> CommandLine::report_extras(const CLI::App& at) const {
  for (const std::string& extra : at.remaining()) {
    if (extra.size() > 1 && extra[0] == '-') {
      const std::string flag = extra.substr(0, extra.find('='));
      std::vector<std::string> names = option_names(at);
      const std::vector<std::string_view> views(names.begin(), names.end());
      return usage_error("unknown option '" + flag + "'" + did_you_mean(flag, views));
    }
    return usage_error("unexpected argument '" + extra + "'");
  }
  return std::nullopt;
}

int CommandLine::usage_error(const std::string& message) const {
  std::cerr << tool_ << ": " << message << "\n(run '" << tool_ << " --help' for the options)\n";
  return kExitBadInput;
}

const CLI::Validator& positive_number() {
  static const CLI::Validator v =
      number_validator([](double x) { return x > 0; }, "NUMBER>0", "a finite number > 0");
  return v;
}

const CLI::Validator& non_negative() {
  static const CLI::Validator v =
      number_validator([](double x) { return x >= 0; }, "NUMBER>=0", "a finite number >= 0");
  return v;
}

const CLI::Validator& time_list() {
  static const CLI::Validator v(
      [](const std::string& text) {
        return parse_time_list(text) ? std::string()
                                     : "must be a comma-separated list of finite times, not '" + text + "'";
      },
      "T1,T2,...");
  return v;
}

CLI::Option* add_format_option(CLI::App& app, io::Format& format) {
  static const CLI::Validator kTextOrJson(
      [](const std::string& v) { return v == "text" || v == "json" ? std::string() : "must be text or json, not '" + v + "'"; },
      "text|json");
  return app
      .add_option_function<std::string>(
          "--format", [&format](const std::string& v) { format = v == "json" ? io::Format::kJson : io::Format::kText; },
          "output format: text or json (default: text)")
      ->check(kTextOrJson)
      ->option_text("text|json");
}

CLI::Option* add_time_list_option(CLI::App& app, const std::string& name, std::string& text,
                                  const std::string& help) {
  return app.add_option(name, text, help)->check(time_list())->option_text("T1,T2,...");
}


// --- Ranges -----------------------------------------------------------------

namespace {

CLI::Validator range_validator(double lo, double hi, bool hi_open) {
  const std::string range = "[" + number_text(lo) + ", " + number_text(hi) + (hi_open ? ")" : "]");
  return CLI::Validator(
      [lo, hi, hi_open, range](const std::string& text) {
        double x = 0;
        const bool in = finite_text(text, x) && x >= lo && (hi_open ? x < hi : x <= hi);
        return in ? std::string() : "must be a number in " + range + ", not '" + text + "'";
      },
      "NUMBER in " + range);
}

}  // namespace

CLI::Validator number_in(double lo, double hi) { return range_validator(lo, hi, false); }

CLI::Validator number_in_half_open(double lo, double hi) { return range_validator(lo, hi, true); }

std::optional<std::uint64_t> parse_count(std::string_view text) {
  std::uint64_t v = 0;
  if (text.empty() || text.front() < '0' || text.front() > '9') return std::nullopt;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return v;
}

CLI::Validator count_in(std::uint64_t lo, std::uint64_t hi) {
  const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  return CLI::Validator(
      [lo, hi, range](const std::string& text) {
        const std::optional<std::uint64_t> n = parse_count(text);
        return n && *n >= lo && *n <= hi ? std::string()
                                         : "must be a whole number in " + range + ", not '" + text + "'";
      },
      "N in " + range);
}


// --- Choices ----------------------------------------------------------------

CLI::Validator one_of(std::vector<std::string> names) {
  std::string list;
  for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
  return CLI::Validator(
      [names = std::move(names), list](const std::string& text) {
        if (std::find(names.begin(), names.end(), text) != names.end()) return std::string();
        const std::vector<std::string_view> views(names.begin(), names.end());
        return "must be one of " + list + ", not '" + text + "'" + did_you_mean(text, views);
      },
      list);
}

}  // namespace sg::cli
