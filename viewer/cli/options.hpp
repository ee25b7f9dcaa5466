// Option parsing shared by the `hanim` subcommands and hanim-view: CLI11, set up the same way for
// every program (the last of a repeated option wins; help on -h/--help to stdout; a usage error
// is one line naming the option, exit status 2), and the number checks they share.
#pragma once

#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <utility>

#include "hanim/core/charconv.hpp"

namespace hanim::cli {

// Help as the commands have always printed it: the usage line first, then what the command
// does, the options (CLI11's table, from the options as declared) and the exit status.
class HelpFormatter : public CLI::Formatter {
 public:
  explicit HelpFormatter(std::string usage) : usage_(std::move(usage)) { column_width(26); }
  std::string make_description(const CLI::App* app) const override {
    std::string d = app->get_description();
    return usage_ + "\n\n" + (d.empty() ? std::string() : d + "\n");
  }
  std::string make_usage(const CLI::App*, std::string) const override { return std::string(); }

 private:
  std::string usage_;
};

// `name` ("hanim parse") prefixes every message; `usage` is the first line of --help.
inline void setup_app(CLI::App& app, std::string usage, std::string description,
                      std::string footer) {
  app.description(std::move(description));
  app.footer(std::move(footer));
  app.formatter(std::make_shared<HelpFormatter>(std::move(usage)));
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app.set_help_flag("-h,--help", "this text");
}

// Parses argv (argv[0] is the program or subcommand name). Returns -1 to go on, 0 after printing
// the help, 2 after printing one line that names what was wrong.
inline int parse_args(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::fputs(app.help().c_str(), stdout);
    return 0;
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "%s: %s (--help lists the options)\n", app.get_name().c_str(), e.what());
    return 2;
  }
  return -1;
}

// A usage error found after parsing (a combination of options): one line, exit status 2.
inline int usage_error(const CLI::App& app, const std::string& message) {
  std::fprintf(stderr, "%s: %s (--help lists the options)\n", app.get_name().c_str(),
               message.c_str());
  return 2;
}

// A number in (lo, hi] (lo_open) or [lo, hi], read as C reads it whatever the locale.
inline CLI::Validator number_in(double lo, double hi, bool lo_open = true) {
  auto text = [](double d) {
    char b[32];
    auto r = core::to_chars(b, b + sizeof b, d);
    return std::string(b, r.ptr);
  };
  std::string range = (lo_open ? "(" : "[") + text(lo) + ", " +
                      (hi == std::numeric_limits<double>::max() ? "inf)" : text(hi) + "]");
  return CLI::Validator(
      [=](std::string& s) -> std::string {
        double d = 0;
        auto r = core::from_chars(s.data(), s.data() + s.size(), d);
        const bool number = r.ec == std::errc() && r.ptr == s.data() + s.size() && std::isfinite(d);
        if (number && (lo_open ? d > lo : d >= lo) && d <= hi) return std::string();
        return "'" + s + "' is not a number in " + range;
      },
      std::string());  // the option's type name and description say what it takes
}
inline CLI::Validator positive_number(double hi = std::numeric_limits<double>::max()) {
  return number_in(0, hi, true);
}

}  // namespace hanim::cli
