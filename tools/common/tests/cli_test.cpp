// The top-level handler: exit codes of CONTRACT.md and one error line.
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
  EXPECT_EQ(err.rfind("error: ", 0), 0u) << err;
  EXPECT_EQ(run_with({"-k", "-3"}, [] {}, &err), 2);
  EXPECT_EQ(count_lines(err), 1) << err;
}

TEST(Cli, InputErrorIsTwo) {
  std::string err;
  EXPECT_EQ(run_with({}, [] { throw fg::InputError("cloud.ply: vertex 3: normal has length 0"); }, &err), 2);
  EXPECT_EQ(err, "error: cloud.ply: vertex 3: normal has length 0\n");
}

TEST(Cli, InvalidArgumentIsTwo) {
  EXPECT_EQ(run_with({}, [] { throw std::invalid_argument("fit: expected at least 4 points"); }), 2);
}

TEST(Cli, CheckFailedIsOne) {
  std::string err;
  EXPECT_EQ(run_with({}, [] { throw fg::CheckFailed("coverage 0.93 below 1"); }, &err), 1);
  EXPECT_EQ(err, "error: coverage 0.93 below 1\n");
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
  std::vector<std::string> args{"fg-test", "--seed", "42", "-q"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  EXPECT_EQ(fg::cli::run(app, int(argv.size()), argv.data(), [] {}), 0);
  EXPECT_EQ(common.seed, 42u);
  EXPECT_EQ(common.verbosity, 0);
  EXPECT_FALSE(fg::cli::progress_enabled());
}

}  // namespace
