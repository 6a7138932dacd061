// The top-level handler: exit codes of formats/README.md and one error line.
#include "common/cli.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

#include "formats/error.hpp"

namespace {

int run_with(std::vector<std::string> args, const std::function<void()>& body, std::string* err = nullptr) {
  CLI::App app{"test tool", "fg-test"};
  fg::cli::Common common;
  fg::cli::add_common(app, common);
  int k = 0;
  app.add_option("-k", k, "a number")->check(CLI::PositiveNumber);
  std::vector<char*> argv;
  args.insert(args.begin(), "fg-test");
  for (auto& a : args) argv.push_back(a.data());
  testing::internal::CaptureStderr();
  const int rc = fg::cli::run(app, int(argv.size()), argv.data(), body);
  const std::string e = testing::internal::GetCapturedStderr();
  if (err) *err = e;
  return rc;
}

int count_lines(const std::string& s) { return int(std::count(s.begin(), s.end(), '\n')); }

TEST(Cli, SuccessIsZero) { EXPECT_EQ(run_with({}, [] {}), 0); }

TEST(Cli, ParseErrorIsTwoWithOneLine) {
  std::string err;
  EXPECT_EQ(run_with({"--no-such-flag"}, [] {}, &err), 2);
  EXPECT_EQ(count_lines(err), 1) << err;
  EXPECT_EQ(err.rfind("fg-test: error: ", 0), 0u) << err;
  EXPECT_EQ(run_with({"-k", "-3"}, [] {}, &err), 2);
  EXPECT_EQ(count_lines(err), 1) << err;
}

TEST(Cli, InputErrorIsTwo) {
  std::string err;
  EXPECT_EQ(run_with({}, [] { throw fg::InputError("cloud.ply: vertex 3: normal has length 0"); }, &err), 2);
  EXPECT_EQ(err, "fg-test: error: cloud.ply: vertex 3: normal has length 0\n");
}

TEST(Cli, InvalidArgumentIsTwo) {
  EXPECT_EQ(run_with({}, [] { throw std::invalid_argument("fit: expected at least 4 points"); }), 2);
}

TEST(Cli, CheckFailedIsOne) {
  std::string err;
  EXPECT_EQ(run_with({}, [] { throw fg::CheckFailed("coverage 0.93 below 1"); }, &err), 1);
  EXPECT_EQ(err, "fg-test: error: coverage 0.93 below 1\n");
}

TEST(Cli, MultiLineMessagesAreFoldedToOneLine) {
  std::string err;
  EXPECT_EQ(run_with({}, [] { throw std::runtime_error("a\nb"); }, &err), 2);
  EXPECT_EQ(count_lines(err), 1) << err;
}

TEST(Cli, SeedAndVerbosityAreParsed) {
  CLI::App app{"t", "fg-test"};
  fg::cli::Common common;
  fg::cli::add_common(app, common);
  fg::cli::add_seed(app, common);
  std::vector<std::string> args{"fg-test", "--seed", "42", "-q"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  EXPECT_EQ(fg::cli::run(app, int(argv.size()), argv.data(), [] {}), 0);
  EXPECT_EQ(common.seed, 42u);
  EXPECT_EQ(common.verbosity, 0);
  EXPECT_FALSE(fg::cli::progress_enabled());
}

TEST(Cli, SeedOnlyWhereAdded) {
  std::string err;
  EXPECT_EQ(run_with({"--seed", "3"}, [] {}, &err), 2);
  EXPECT_NE(err.find("--seed"), std::string::npos) << err;
}

TEST(Cli, EmptyStdinNamesTheInput) {
  std::string err;
  EXPECT_EQ(run_with({}, [] { throw fg::InputError("<stdin>: empty file"); }, &err), 2);
  EXPECT_EQ(err.rfind("fg-test: error: <stdin>: empty input", 0), 0u) << err;
  EXPECT_EQ(run_with({}, [] { throw fg::InputError("a.ply: empty file"); }, &err), 2);
  EXPECT_EQ(err, "fg-test: error: a.ply: empty file\n");
}

TEST(Cli, SummaryNumbers) {
  EXPECT_EQ(fg::cli::num(0.070834), "0.07083");
  EXPECT_EQ(fg::cli::qty(2.2004e-5, "m^3"), "2.2e-05 m^3");
  EXPECT_EQ(fg::cli::num(12345.6), "1.235e+04");
  EXPECT_EQ(fg::cli::fraction(0.99996), "0.9999");
  EXPECT_EQ(fg::cli::fraction(1.0), "1");
  EXPECT_EQ(fg::cli::fraction(0.5), "0.5");
}

TEST(Cli, ExpertOptionsOnlyInHelpAll) {
  for (const char* flag : {"--help", "--help-all"}) {
    CLI::App app{"t", "fg-test"};
    fg::cli::Common common;
    fg::cli::add_common(app, common);
    double g = 1;
    fg::cli::expert(app.add_option("--gain", g, "a gain"), "Expert: test");
    std::vector<std::string> args{"fg-test", flag};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    testing::internal::CaptureStdout();
    EXPECT_EQ(fg::cli::run(app, int(argv.size()), argv.data(), [] {}), 0);
    const std::string out = testing::internal::GetCapturedStdout();
    EXPECT_EQ(out.find("--gain") != std::string::npos, std::string(flag) == "--help-all") << flag << out;
  }
}

TEST(Cli, ExpertOptionErrorsNameTheOption) {
  CLI::App app{"t", "fg-test"};
  fg::cli::Common common;
  fg::cli::add_common(app, common);
  double g = 1;
  fg::cli::expert(app.add_option("--gain", g, "a gain")->check(fg::cli::in_range(0, 1)));
  std::vector<std::string> args{"fg-test", "--gain", "5"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  testing::internal::CaptureStderr();
  EXPECT_EQ(fg::cli::run(app, int(argv.size()), argv.data(), [] {}), 2);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(err.rfind("fg-test: error: --gain: ", 0), 0u) << err;
}

}  // namespace
