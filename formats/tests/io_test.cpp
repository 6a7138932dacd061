// Tests for formats/io.hpp.
#include "formats/io.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "formats/error.hpp"

namespace fs = std::filesystem;
using fg::InputError;

namespace {

struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& tag) {
    path = fs::temp_directory_path() / ("fg_io_test_" + std::to_string(::getpid()) + "_" + tag);
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(path)) out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
  }
};

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

void spit(const fs::path& p, const std::string& s) {
  std::ofstream f(p, std::ios::binary);
  f << s;
}

// Shortest decimal that round-trips, found by trying every precision with printf (the oracle).
std::string shortest_by_printf(double v) {
  for (int prec = 1; prec <= 17; ++prec) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*g", prec, v);
    if (std::strtod(buf, nullptr) == v) return buf;
  }
  return "";
}

// Significant digits of a decimal number in text form.
int significant_digits(const std::string& s) {
  std::string mant = s.substr(0, s.find_first_of("eE"));
  std::string digits;
  for (char c : mant)
    if (c >= '0' && c <= '9') digits += c;
  const auto b = digits.find_first_not_of('0');
  if (b == std::string::npos) return 1;
  digits = digits.substr(b);
  const auto e = digits.find_last_not_of('0');
  return static_cast<int>(e + 1);
}

}  // namespace

TEST(FormatDouble, RoundTripsRandomDoublesInShortestForm) {
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> unit(-1, 1);
  for (int i = 0; i < 200000; ++i) {
    // Half raw bit patterns (every exponent, subnormals), half everyday magnitudes.
    const double v = (i % 2) ? std::bit_cast<double>(rng()) : unit(rng) * std::pow(10.0, static_cast<int>(rng() % 7) - 3);
    if (!std::isfinite(v)) continue;
    const std::string s = fg::format_double(v);
    const double back = std::strtod(s.c_str(), nullptr);
    ASSERT_EQ(std::bit_cast<std::uint64_t>(back), std::bit_cast<std::uint64_t>(v)) << s;
    if (i % 10) continue;  // the printf oracle is slow: check shortness on a tenth
    // Never longer than the shortest printf form; in scientific form never more digits.
    const std::string oracle = shortest_by_printf(v);
    ASSERT_LE(s.size(), oracle.size()) << s << " vs " << oracle;
    if (s.find('e') != std::string::npos) {
      ASSERT_LE(significant_digits(s), significant_digits(oracle)) << s << " vs " << oracle;
    }
  }
}

TEST(FormatDouble, SpecialValues) {
  EXPECT_EQ(fg::format_double(0.0), "0");
  EXPECT_EQ(fg::format_double(-0.0), "-0");
  EXPECT_EQ(fg::format_double(0.1), "0.1");
  EXPECT_EQ(fg::format_double(1.0 / 3), "0.3333333333333333");
  EXPECT_EQ(fg::format_double(1e-5), "1e-05");
  EXPECT_EQ(fg::format_double(123456789.0), "123456789");
  const double dmin = std::numeric_limits<double>::denorm_min();
  EXPECT_EQ(std::strtod(fg::format_double(dmin).c_str(), nullptr), dmin);
  const double dmax = std::numeric_limits<double>::max();
  EXPECT_EQ(std::strtod(fg::format_double(dmax).c_str(), nullptr), dmax);
}

TEST(DisplayName, StdinAndPaths) {
  EXPECT_EQ(fg::display_name("-"), "<stdin>");
  EXPECT_EQ(fg::display_name(""), "<stdin>");
  EXPECT_EQ(fg::display_name("a/b.ply"), "a/b.ply");
}

TEST(ReadAll, FileMissingAndDirectory) {
  TempDir dir("read");
  std::string bytes = "ply\n";
  bytes += '\0';
  bytes += "\r\n\xff";
  spit(dir.path / "f.bin", bytes);
  EXPECT_EQ(fg::read_all((dir.path / "f.bin").string()), bytes);  // binary, byte for byte
  const std::string missing = (dir.path / "nope.ply").string();
  try {
    fg::read_all(missing);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), missing + ": cannot open: No such file or directory");
  }
  try {
    fg::read_all(dir.path.string());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), dir.path.string() + ": cannot open: is a directory");
  }
}

TEST(WriteAtomic, WritesAndReplaces) {
  TempDir dir("ok");
  const fs::path p = dir.path / "out.txt";
  fg::write_atomic(p.string(), [](std::ostream& o) { o << "first"; });
  EXPECT_EQ(slurp(p), "first");
  fg::write_atomic(p.string(), [](std::ostream& o) { o << "second\n"; });
  EXPECT_EQ(slurp(p), "second\n");
  EXPECT_EQ(dir.names(), std::vector<std::string>{"out.txt"});  // no temporary left
}

mode_t mode_of(const fs::path& p) {
  struct stat st {};
  EXPECT_EQ(::stat(p.c_str(), &st), 0);
  return st.st_mode & 07777;
}

// A new file gets 0666 less the umask; a replaced file keeps its own mode (forcing 0644
// would make a 0600 file world-readable).
TEST(WriteAtomic, ModeFromUmaskOrReplacedFile) {
  TempDir dir("mode");
  const mode_t old_mask = ::umask(027);
  fg::write_atomic((dir.path / "new.txt").string(), [](std::ostream& o) { o << "x"; });
  EXPECT_EQ(mode_of(dir.path / "new.txt"), 0640u);
  ::umask(0);
  fg::write_atomic((dir.path / "new0.txt").string(), [](std::ostream& o) { o << "x"; });
  EXPECT_EQ(mode_of(dir.path / "new0.txt"), 0666u);
  ::umask(022);
  spit(dir.path / "secret.txt", "old");
  ASSERT_EQ(::chmod((dir.path / "secret.txt").c_str(), 0600), 0);
  fg::write_atomic((dir.path / "secret.txt").string(), [](std::ostream& o) { o << "new"; });
  EXPECT_EQ(mode_of(dir.path / "secret.txt"), 0600u);
  EXPECT_EQ(slurp(dir.path / "secret.txt"), "new");
  ASSERT_EQ(::chmod((dir.path / "secret.txt").c_str(), 0751), 0);
  fg::write_atomic((dir.path / "secret.txt").string(), [](std::ostream& o) { o << "again"; });
  EXPECT_EQ(mode_of(dir.path / "secret.txt"), 0751u);
  ::umask(old_mask);
}

bool is_char_device(const fs::path& p) {
  struct stat st {};
  return ::lstat(p.c_str(), &st) == 0 && S_ISCHR(st.st_mode);
}

// Device nodes made here with mknod (never the real /dev ones): written straight, never replaced.
// 1,3 is the null device, 1,7 the full device (every write fails with ENOSPC).
TEST(WriteAtomic, DevicesAreWrittenThroughNotReplaced) {
  TempDir dir("dev");
  const fs::path null_dev = dir.path / "null", full_dev = dir.path / "full";
  if (::mknod(null_dev.c_str(), S_IFCHR | 0666, makedev(1, 3)) != 0 ||
      ::mknod(full_dev.c_str(), S_IFCHR | 0666, makedev(1, 7)) != 0)
    GTEST_SKIP() << "mknod not permitted here (needs root)";
  fg::write_atomic(null_dev.string(), [](std::ostream& o) { o << std::string(100000, 'x'); });
  EXPECT_TRUE(is_char_device(null_dev));
  try {
    fg::write_atomic(full_dev.string(), [](std::ostream& o) { o << std::string(100000, 'x'); });
    ADD_FAILURE() << "a write to the full device succeeded";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), full_dev.string() + ": write failed: No space left on device");
  }
  EXPECT_TRUE(is_char_device(full_dev));
  EXPECT_EQ(dir.names(), (std::vector<std::string>{"full", "null"}));  // no temporary left
}

TEST(WriteAtomic, FifoIsWrittenThrough) {
  TempDir dir("fifo");
  const fs::path fifo = dir.path / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::string got;
  std::thread reader([&] { got = slurp(fifo); });
  fg::write_atomic(fifo.string(), [](std::ostream& o) { o << "through the pipe\n"; });
  reader.join();
  EXPECT_EQ(got, "through the pipe\n");
  struct stat st {};
  ASSERT_EQ(::lstat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
}

// A symbolic link is followed: its target is replaced (keeping its mode), the link stays a link;
// a dangling link creates its target; a loop is an error.
TEST(WriteAtomic, SymlinksAreFollowed) {
  TempDir dir("link");
  fs::create_directories(dir.path / "sub");
  spit(dir.path / "sub" / "real.txt", "old");
  ASSERT_EQ(::chmod((dir.path / "sub" / "real.txt").c_str(), 0600), 0);
  fs::create_symlink("sub/real.txt", dir.path / "link.txt");
  fs::create_symlink("link.txt", dir.path / "link2.txt");
  fg::write_atomic((dir.path / "link2.txt").string(), [](std::ostream& o) { o << "new"; });
  EXPECT_TRUE(fs::is_symlink(dir.path / "link.txt"));
  EXPECT_TRUE(fs::is_symlink(dir.path / "link2.txt"));
  EXPECT_EQ(slurp(dir.path / "sub" / "real.txt"), "new");
  EXPECT_EQ(mode_of(dir.path / "sub" / "real.txt"), 0600u);
  fs::create_symlink("sub/made.txt", dir.path / "dangling.txt");
  fg::write_atomic((dir.path / "dangling.txt").string(), [](std::ostream& o) { o << "made"; });
  EXPECT_TRUE(fs::is_symlink(dir.path / "dangling.txt"));
  EXPECT_EQ(slurp(dir.path / "sub" / "made.txt"), "made");
  fs::create_symlink("loop_b", dir.path / "loop_a");
  fs::create_symlink("loop_a", dir.path / "loop_b");
  EXPECT_THROW(fg::write_atomic((dir.path / "loop_a").string(), [](std::ostream& o) { o << "x"; }), InputError);
  EXPECT_EQ(dir.names(), (std::vector<std::string>{"dangling.txt", "link.txt", "link2.txt", "loop_a", "loop_b", "sub"}));
}

TEST(WriteAtomic, DirectoryIsRefused) {
  TempDir dir("isdir");
  fs::create_directories(dir.path / "d");
  try {
    fg::write_atomic((dir.path / "d").string(), [](std::ostream& o) { o << "x"; });
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), (dir.path / "d").string() + ": cannot write: is a directory");
  }
}

// Standard input is compared with the target by device and inode (`tool - -o c.ply < c.ply`).
TEST(WriteAtomic, RefusesStdinAsTarget) {
  TempDir dir("stdin_target");
  const fs::path in = dir.path / "c.ply";
  spit(in, "input data");
  ASSERT_NE(std::freopen(in.c_str(), "rb", stdin), nullptr);
  try {
    fg::write_atomic(in.string(), [](std::ostream& o) { o << "out"; }, {"-"});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), in.string() + ": refusing to overwrite an input file (standard input)");
  }
  EXPECT_EQ(slurp(in), "input data");
}

// All outputs of a run are committed together or not at all; two outputs on one file (or both on
// stdout) are refused before anything is written.
TEST(OutputSet, AllOrNothing) {
  TempDir dir("set");
  const fs::path a = dir.path / "a.csv", b = dir.path / "b.json";
  {
    fg::OutputSet out;
    out.add(a.string(), [](std::ostream& o) { o << "a"; });
    out.add((dir.path / "missing" / "r.json").string(), [](std::ostream& o) { o << "r"; });
    EXPECT_THROW(out.commit(), InputError);
  }
  EXPECT_TRUE(dir.names().empty());
  {
    fg::OutputSet out;
    out.add(a.string(), [](std::ostream& o) { o << "a"; });
    out.add(b.string(), [](std::ostream&) { throw std::invalid_argument("report: bad"); });
    EXPECT_THROW(out.commit(), std::invalid_argument);
  }
  EXPECT_TRUE(dir.names().empty());
  const auto refused = [&](const std::string& p1, const std::string& p2) {
    fg::OutputSet out;
    out.add(p1, [](std::ostream& o) { o << "1"; });
    out.add(p2, [](std::ostream& o) { o << "2"; });
    try {
      out.commit();
      ADD_FAILURE() << p1 << " " << p2;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("refusing to write two outputs to one file"), std::string::npos) << e.what();
    }
  };
  refused(a.string(), a.string());
  refused(a.string(), (dir.path / "." / "a.csv").string());
  refused("-", "-");
  EXPECT_TRUE(dir.names().empty());
  spit(a, "old");
  fs::create_symlink("a.csv", dir.path / "alias.csv");
  refused(a.string(), (dir.path / "alias.csv").string());
  EXPECT_EQ(slurp(a), "old");
  fg::OutputSet out;
  out.add(a.string(), [](std::ostream& o) { o << "A"; });
  out.add(b.string(), [](std::ostream& o) { o << "B"; });
  out.commit();
  EXPECT_EQ(slurp(a), "A");
  EXPECT_EQ(slurp(b), "B");
}

// A signal during a commit removes the temporary before the process ends by that signal.
TEST(OutputSet, SignalRemovesTemporary) {
  for (int sig : {SIGTERM, SIGINT, SIGHUP, SIGQUIT, SIGALRM, SIGUSR1, SIGUSR2, SIGKILL}) {
    TempDir dir("signal" + std::to_string(sig));
    const fs::path p = dir.path / "big.ply";
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      fg::write_atomic(p.string(), [&](std::ostream& o) {
        o << std::string(1 << 20, 'x');
        o.flush();
        ::raise(sig);
        o << "never";
      });
      ::_exit(0);
    }
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    EXPECT_TRUE(WIFSIGNALED(status)) << status;
    if (WIFSIGNALED(status)) {
      EXPECT_EQ(WTERMSIG(status), sig);
    }
    EXPECT_TRUE(dir.names().empty()) << "left: " << (dir.names().empty() ? "" : dir.names()[0]);
  }
}

// A file size limit (ulimit -f) is a failed write with its reason, not a death by SIGXFSZ; nothing
// is left, and an existing target keeps its content.
TEST(WriteAtomic, FileSizeLimitIsAWriteError) {
  TempDir dir("fsize");
  const fs::path p = dir.path / "big.ply";
  spit(p, "old");
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    struct rlimit lim {65536, 65536};
    ::setrlimit(RLIMIT_FSIZE, &lim);
    try {
      fg::write_atomic(p.string(), [](std::ostream& o) { o << std::string(1 << 20, 'x'); });
    } catch (const InputError& e) {
      ::_exit(std::string(e.what()).find("big.ply: write failed: File too large") != std::string::npos ? 42 : 43);
    }
    ::_exit(44);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status)) << "ended by signal " << (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  EXPECT_EQ(WEXITSTATUS(status), 42);
  EXPECT_EQ(slurp(p), "old");
  EXPECT_EQ(dir.names(), std::vector<std::string>{"big.ply"});
}

// A name at the file system's limit (NAME_MAX 255 on Linux) is written and replaced: the
// temporary's name is short.
TEST(WriteAtomic, LongestNameWorks) {
  TempDir dir("long");
  for (std::size_t len : {249u, 255u}) {
    const fs::path p = dir.path / std::string(len, 'n');
    fg::write_atomic(p.string(), [](std::ostream& o) { o << "one"; });
    fg::write_atomic(p.string(), [](std::ostream& o) { o << "two"; });
    EXPECT_EQ(slurp(p), "two") << len;
  }
  EXPECT_EQ(dir.names().size(), 2u);
}

TEST(WriteAtomic, WriterThrowsLeavesNothing) {
  TempDir dir("throw");
  const fs::path p = dir.path / "out.ply";
  auto failing = [](std::ostream& o) {
    o << std::string(100000, 'x');  // partial output, then failure
    throw InputError("cloud.ply: vertex 3: normal has length 0");
  };
  try {
    fg::write_atomic(p.string(), failing);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "cloud.ply: vertex 3: normal has length 0");
  }
  EXPECT_TRUE(dir.names().empty());  // neither the output nor a temporary
  // Over an existing file: the old content stays, no temporary.
  spit(p, "old");
  EXPECT_THROW(fg::write_atomic(p.string(), [](std::ostream&) { throw std::runtime_error("boom"); }),
               std::runtime_error);
  EXPECT_EQ(slurp(p), "old");
  EXPECT_EQ(dir.names(), std::vector<std::string>{"out.ply"});
}

TEST(WriteAtomic, RefusesToOverwriteAnInput) {
  TempDir dir("input");
  const fs::path in = dir.path / "cloud.ply";
  spit(in, "input data");
  auto w = [](std::ostream& o) { o << "output"; };
  auto expect_refused = [&](const std::string& target) {
    try {
      fg::write_atomic(target, w, {"-", (dir.path / "other.ply").string(), in.string()});
      ADD_FAILURE() << target;
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()), target + ": refusing to overwrite an input file");
    }
  };
  expect_refused(in.string());
  expect_refused((dir.path / "." / "cloud.ply").string());
  expect_refused((dir.path / ".." / dir.path.filename() / "cloud.ply").string());
  fs::create_symlink(in, dir.path / "link.ply");
  expect_refused((dir.path / "link.ply").string());
  fs::create_hard_link(in, dir.path / "hard.ply");
  expect_refused((dir.path / "hard.ply").string());
  EXPECT_EQ(slurp(in), "input data");
  EXPECT_EQ(dir.names(), (std::vector<std::string>{"cloud.ply", "hard.ply", "link.ply"}));
  // A different file is fine.
  fg::write_atomic((dir.path / "out.ply").string(), w, {in.string()});
  EXPECT_EQ(slurp(dir.path / "out.ply"), "output");
}

TEST(WriteAtomic, MissingDirectory) {
  TempDir dir("nodir");
  const std::string p = (dir.path / "no" / "out.json").string();
  try {
    fg::write_atomic(p, [](std::ostream& o) { o << "x"; });
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), p + ": cannot write: no such directory " + (dir.path / "no").string());
  }
  EXPECT_TRUE(dir.names().empty());
}

TEST(WriteAtomic, StdoutOnlyOnSuccess) {
  // "-": buffered; a throwing writer prints nothing.
  testing::internal::CaptureStdout();
  EXPECT_THROW(fg::write_atomic("-", [](std::ostream& o) {
    o << "partial";
    throw InputError("x");
  }),
               InputError);
  fg::write_atomic("-", [](std::ostream& o) { o << "whole\n"; });
  EXPECT_EQ(testing::internal::GetCapturedStdout(), "whole\n");
}

TEST(ReadAll, DashIsStdin) {
  TempDir dir("stdin");
  std::string bytes(300000, 'a');
  bytes[1] = '\0';
  bytes.back() = '\xfe';
  spit(dir.path / "in.bin", bytes);
  ASSERT_NE(std::freopen((dir.path / "in.bin").c_str(), "rb", stdin), nullptr);
  EXPECT_EQ(fg::read_all("-"), bytes);
  ASSERT_NE(std::freopen((dir.path / "in.bin").c_str(), "rb", stdin), nullptr);
  EXPECT_EQ(fg::read_all(""), bytes);
}

// The stdout body is held in 1 MiB blocks: a body of several blocks, written in pieces of every
// size (single chars, short and long writes, writes straddling and exactly filling a block),
// comes out byte for byte; a writer that throws after several blocks still prints nothing.
TEST(WriteAtomic, StdoutLargeBodyAcrossBlocks) {
  std::mt19937_64 rng(77);
  std::string body;
  std::vector<std::size_t> pieces;
  while (body.size() < (3u << 20) + 12345) {
    const std::size_t n = (rng() % 4 == 0) ? 1 : (rng() % 3 == 0) ? (rng() % 2000000) : (rng() % 300);
    pieces.push_back(n);
    for (std::size_t i = 0; i < n; ++i) body += static_cast<char>(rng() & 0xff);
  }
  pieces.push_back((((body.size() >> 20) + 1) << 20) - body.size());  // ends exactly on a block boundary
  for (std::size_t i = 0; i < pieces.back(); ++i) body += static_cast<char>(rng() & 0xff);
  auto write_pieces = [&](std::ostream& o) {
    std::size_t at = 0;
    for (std::size_t n : pieces) {
      if (n == 1)
        o.put(body[at]);
      else
        o.write(body.data() + at, static_cast<std::streamsize>(n));
      at += n;
    }
  };
  testing::internal::CaptureStdout();
  EXPECT_THROW(fg::write_atomic("-", [&](std::ostream& o) {
    write_pieces(o);
    throw InputError("late failure");
  }),
               InputError);
  fg::write_atomic("-", write_pieces);
  const std::string got = testing::internal::GetCapturedStdout();
  ASSERT_EQ(got.size(), body.size());
  EXPECT_TRUE(got == body);
}

// One number parser for every text field (the sweep table, PLY comments, --alpha): the whole
// string, finite, else nullopt / InputError naming the field.
TEST(ParseDouble, WholeStringFiniteOnly) {
  EXPECT_EQ(fg::parse_double("0.25"), 0.25);
  EXPECT_EQ(fg::parse_double("-1e-3"), -1e-3);
  for (const char* bad : {"", "x", "1x", "0.5 ", "nan", "inf", "-inf", "1e400"})
    EXPECT_FALSE(fg::parse_double(bad).has_value()) << bad;
  EXPECT_EQ(fg::parse_finite("3", "t.csv: line 2: k"), 3.0);
  try {
    fg::parse_finite("abc", "t.csv: line 2: k");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "t.csv: line 2: k: not a number 'abc'");
  }
}

// An endless device or stream costs at most kMaxInputBytes; a regular file beyond it is
// refused from its size.
TEST(ReadAll, BoundedForDevicesStreamsAndLargeFiles) {
  try {
    fg::read_all("/dev/zero");
    FAIL() << "no error";
  } catch (const fg::InputError& e) {
    EXPECT_EQ(std::string(e.what()), "/dev/zero: input larger than the limit of 64 MiB (a stream or device read past it)");
  }
  try {
    fg::read_all("/dev/zero", 1000);
    FAIL() << "no error";
  } catch (const fg::InputError& e) {
    EXPECT_EQ(std::string(e.what()), "/dev/zero: input larger than the limit of 1000 bytes (a stream or device read past it)");
  }
  std::istringstream in(std::string(5000, 'x'));
  EXPECT_THROW(fg::read_all(in, "s", 4096), fg::InputError);
  std::istringstream fits(std::string(4096, 'x'));
  EXPECT_EQ(fg::read_all(fits, "s", 4096).size(), 4096u);
  const fs::path big = fs::temp_directory_path() / ("fg_io_big_" + std::to_string(::getpid()));
  { std::ofstream f(big); }
  fs::resize_file(big, (std::uintmax_t{200} << 20));  // sparse: no disk used
  try {
    fg::read_all(big.string());
    ADD_FAILURE() << "no error";
  } catch (const fg::InputError& e) {
    EXPECT_EQ(std::string(e.what()), big.string() + ": input larger than the limit of 64 MiB (209715200 bytes)");
  }
  fs::remove(big);
}
