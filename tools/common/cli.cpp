#include "cli.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <stdexcept>
#include <memory>
#include <set>
#include <utility>
#include <vector>

#include "formats/error.hpp"
#include "formats/io.hpp"

#ifndef FG_VERSION
#define FG_VERSION "0.0.0"
#endif

namespace fg::cli {
namespace {
Common* g_common = nullptr;
std::string g_tool = "fg";

// --help leaves out the groups of expert() options; --help-all shows them. (CLI11 hides an option
// of group "" too, but then also drops its name from the errors about it.)
std::set<std::string> g_expert_groups;
bool g_show_expert = false;
class Formatter : public CLI::Formatter {
 public:
  std::string make_group(std::string group, bool is_positional, std::vector<const CLI::Option*> opts) const override {
    if (!g_show_expert && g_expert_groups.count(group)) return "";
    return CLI::Formatter::make_group(std::move(group), is_positional, std::move(opts));
  }
  std::string make_help(const CLI::App* app, std::string name, CLI::AppFormatMode mode) const override {
    std::string h = CLI::Formatter::make_help(app, std::move(name), mode);
    for (std::size_t i; (i = h.find("\n\n\n")) != std::string::npos;) h.erase(i, 1);  // left by hidden groups
    return h;
  }
};

bool stdin_is_pipe() {
  struct stat st {};
  return ::fstat(STDIN_FILENO, &st) == 0 && S_ISFIFO(st.st_mode);
}

// The readers say "<stdin>: empty file"; on a pipe the likely cause is the command before it.
std::string worded(std::string m) {
  const std::string empty_stdin = fg::display_name("-") + ": empty file";
  if (m == empty_stdin)
    m = fg::display_name("-") + ": empty input" + (stdin_is_pipe() ? " (did the previous command in the pipe fail?)" : "");
  return m;
}

void error_line(const std::string& msg) {
  // One line: fold any newline a message might carry.
  std::string m = worded(msg);
  for (char& c : m)
    if (c == '\n' || c == '\r') c = ' ';
  std::fprintf(stderr, "%s: error: %s\n", g_tool.c_str(), m.c_str());
  std::fflush(stderr);
}
}  // namespace

CLI::Validator in_range(double lo, double hi, bool open_low) {
  const std::string range = (open_low ? "(" : "[") + fg::format_double(lo) + ", " + fg::format_double(hi) + "]";
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        const bool number = !text.empty() && end == text.c_str() + text.size();
        if (number && std::isfinite(v) && (open_low ? v > lo : v >= lo) && v <= hi) return "";
        return "must be a finite number in " + range + ", got '" + text + "'";
      },
      "NUMBER in " + range);
}

void add_common(CLI::App& app, Common& common) {
  g_common = &common;
  app.set_version_flag("--version", std::string(app.get_name().empty() ? "fghocbf" : app.get_name()) +
                                         " (fghocbf) " FG_VERSION);
  app.formatter(std::make_shared<Formatter>());
  app.set_help_all_flag("--help-all", "Print every option, the expert ones included, and exit");
  app.add_flag("-q,--quiet", common.quiet, "Only errors on stderr");
  app.add_flag("-v,--verbose", common.verbose, "More detail on stderr");
  app.add_flag("--progress", common.progress, "Draw progress on stderr even when it is not a terminal");
}

void add_seed(CLI::App& app, Common& common) {
  app.add_option("--seed", common.seed, "Random seed; the same inputs and seed give byte-identical output")
      ->check(CLI::Validator(
          [](std::string& t) -> std::string {
            std::uint64_t v = 0;  // 2^64 and beyond do not fit: refused, never clamped
            const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
            return !t.empty() && t.find_first_not_of("0123456789") == std::string::npos && ec == std::errc() &&
                           end == t.data() + t.size()
                       ? ""
                       : "must be an integer in [0, 2^64), got '" + t + "'";
          },
          "UINT64"))
      ->capture_default_str();
}

CLI::Option* expert(CLI::Option* opt, const std::string& group) {
  g_expert_groups.insert(group);
  return opt->group(group);
}

std::string num(double v) {
  if (!std::isfinite(v)) return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

std::string qty(double v, const std::string& unit) { return num(v) + " " + unit; }

std::string fraction(double v) {
  if (v < 1.0 && v >= 0.99995) return "0.9999";
  return num(v);
}

int verbosity() { return g_common ? g_common->verbosity : 1; }
bool progress_enabled() {
  if (!g_common || g_common->quiet) return false;
  return g_common->progress || ::isatty(STDERR_FILENO);
}

void info(const std::string& msg) {
  if (verbosity() >= 1) std::fprintf(stderr, "%s: %s\n", g_tool.c_str(), msg.c_str());
}
void debug(const std::string& msg) {
  if (verbosity() >= 2) std::fprintf(stderr, "%s: %s\n", g_tool.c_str(), msg.c_str());
}
void warn(const std::string& msg) { std::fprintf(stderr, "%s: warning: %s\n", g_tool.c_str(), msg.c_str()); }

int run(CLI::App& app, int argc, char** argv, const std::function<void()>& body) {
  if (!app.get_name().empty()) g_tool = app.get_name();
  g_show_expert = false;
  try {
    try {
      app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
      return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
      g_show_expert = true;
      return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
      return app.exit(e);
    } catch (const CLI::ParseError& e) {
      error_line(std::string(e.what()) + " (see --help)");
      return 2;
    }
    if (g_common) g_common->verbosity = g_common->quiet ? 0 : (g_common->verbose ? 2 : 1);
    body();
    std::fflush(stdout);
    return 0;
  } catch (const fg::CheckFailed& e) {
    error_line(e.what());
    return 1;
  } catch (const fg::InputError& e) {
    error_line(e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    error_line(e.what());
    return 2;
  } catch (const std::bad_alloc&) {
    error_line("out of memory (input too large?)");
    return 2;
  } catch (const std::exception& e) {
    error_line(std::string("internal error: ") + e.what());
    return 2;
  } catch (...) {
    error_line("internal error: unknown exception");
    return 2;
  }
}

Progress::Progress(std::string label, std::uint64_t total)
    : label_(std::move(label)), total_(total), enabled_(progress_enabled()) {
  start_ = last_ = std::chrono::steady_clock::now();
}

Progress::~Progress() { finish(); }

void Progress::update(std::uint64_t done) {
  if (!enabled_ || finished_) return;
  const auto now = std::chrono::steady_clock::now();
  if (done < total_ && now - last_ < std::chrono::milliseconds(100)) return;
  last_ = now;
  draw(done);
}

void Progress::draw(std::uint64_t done) {
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double frac = total_ ? std::min(1.0, double(done) / double(total_)) : 1.0;
  const int width = 30;
  const int filled = int(std::lround(frac * width));
  const double rate = elapsed > 0 ? double(done) / elapsed : 0.0;
  const double left = rate > 0 ? double(total_ - std::min(done, total_)) / rate : 0.0;
  std::string bar(std::size_t(filled), '#');
  bar.resize(width, '.');
  std::fprintf(stderr, "\r%s [%s] %3d%% %llu/%llu %.0f/s left %.1fs ", label_.c_str(), bar.c_str(),
               int(std::lround(frac * 100)), (unsigned long long)done, (unsigned long long)total_, rate, left);
  std::fflush(stderr);
}

void Progress::finish() {
  if (!enabled_ || finished_) return;
  draw(total_);
  std::fprintf(stderr, "\n");
  finished_ = true;
}

std::function<void(double)> Progress::callback() {
  return [this](double f) { update(std::uint64_t(std::llround(f * double(total_)))); };
}

}  // namespace fg::cli
