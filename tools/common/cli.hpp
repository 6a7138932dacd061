// The one top-level handler every tool uses (formats/README.md "Streams and exit codes").
//   int main(int argc, char** argv) {
//     CLI::App app{"fg-x: what it does", "fg-x"};
//     fg::cli::Common common; fg::cli::add_common(app, common);
//     fg::cli::add_seed(app, common);   // only a tool whose output depends on a random choice
//     ... app.add_option(...) ...; fg::cli::expert(app.add_option(...));  // --help-all only
//     return fg::cli::run(app, argc, argv, [&] { ...; });
//   }
// run() parses (CLI11 errors -> exit 2), calls the body, and maps exceptions to exit codes:
// fg::InputError, std::invalid_argument, CLI::ParseError -> 2; fg::CheckFailed -> 1; any other
// exception -> 2 ("internal error: ..."). Each failure prints exactly one line on stderr:
// "<tool>: error: <message>"; an empty standard input is worded as the failure of the command
// before it in a pipe ("<stdin>: empty input (did the previous command in the pipe fail?)").
// The body may return normally (exit 0) or call fail_check().
#pragma once
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdint>
#include <functional>
#include <string>

namespace fg::cli {

struct Common {
  std::uint64_t seed = 1;  // --seed: every random choice derives from it
  int verbosity = 1;       // 0 with -q, 2 with -v
  bool progress = false;   // --progress: draw progress even when stderr is not a terminal
  bool quiet = false;
  bool verbose = false;
};

// A flag's value must be a finite number in [lo, hi] (NaN, inf and anything else refused, exit 2):
//   app.add_option("--tolerance", t)->check(fg::cli::in_range(0, 1e3));
// open_low: (lo, hi] instead, for quantities that must be positive.
CLI::Validator in_range(double lo, double hi, bool open_low = false);
inline CLI::Validator positive(double hi) { return in_range(0.0, hi, true); }

// Adds --version, --help-all, -q/--quiet, -v/--verbose, --progress.
void add_common(CLI::App& app, Common& common);
// Adds --seed (into common.seed), for the tools whose output depends on it.
void add_seed(CLI::App& app, Common& common);
// Hides an option from --help; --help-all lists it under `group`. Returns the option.
CLI::Option* expert(CLI::Option* opt, const std::string& group = "Expert options");

// Numbers in the human summary lines: 4 significant digits ("0.07083", "1.263e-05"), with a unit.
// Machine outputs (JSON, CSV, PLY) keep fg::format_double's round-trip form.
std::string num(double v);
std::string qty(double v, const std::string& unit);
// A fraction in [0, 1] to 4 digits that reads 1 only when it is 1 (0.99996 -> "0.9999").
std::string fraction(double v);

int run(CLI::App& app, int argc, char** argv, const std::function<void()>& body);

// Messages on stderr: info (shown unless -q), debug (only with -v), warn (always).
void info(const std::string& msg);
void debug(const std::string& msg);
void warn(const std::string& msg);
int verbosity();

// A progress bar on stderr, drawn only when stderr is a terminal or --progress was given, and
// never with -q. Shows done/total, rate and time left; redrawn at most 10 times a second.
class Progress {
 public:
  Progress(std::string label, std::uint64_t total);
  ~Progress();
  void update(std::uint64_t done);
  void finish();
  // As a callback for library functions taking std::function<void(double fraction)>.
  std::function<void(double)> callback();
  bool enabled() const { return enabled_; }

 private:
  std::string label_;
  std::uint64_t total_;
  bool enabled_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_, last_;
  void draw(std::uint64_t done);
};

bool progress_enabled();

}  // namespace fg::cli
