#include "formats/io.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <mutex>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <streambuf>
#include <vector>

#include "formats/error.hpp"

namespace fg {
namespace fs = std::filesystem;

static bool is_stdio(const std::string& path) { return path.empty() || path == "-"; }

std::string display_name(const std::string& path) { return is_stdio(path) ? "<stdin>" : path; }

[[noreturn]] static void too_large(const std::string& name, std::size_t max, const std::string& how) {
  const std::string limit = max % (1u << 20) == 0 ? std::to_string(max >> 20) + " MiB" : std::to_string(max) + " bytes";
  throw InputError(name + ": input larger than the limit of " + limit + " (" + how + ")");
}

// Reads the rest of f onto out in fixed 1 MiB blocks, joined once at the end: growing one buffer
// geometrically held the old and the new buffer at once (1.5 to 2 times the limit for /dev/zero),
// and an ostringstream copied itself again and again (seconds for a 50 MB cloud). At most max
// bytes in all; more is refused (an endless device such as /dev/zero), having held at
// most max bytes.
static bool read_blocks(std::FILE* f, std::string& out, const std::string& name, std::size_t max) {
  constexpr std::size_t kBlock = std::size_t{1} << 20;
  std::vector<std::unique_ptr<char[]>> blocks;
  std::size_t total = out.size(), last = kBlock;
  while (true) {
    if (last == kBlock) {
      blocks.push_back(std::make_unique_for_overwrite<char[]>(kBlock));
      last = 0;
    }
    const std::size_t got = std::fread(blocks.back().get() + last, 1, kBlock - last, f);
    last += got;
    total += got;
    if (total > max) too_large(name, max, "a stream or device read past it");
    if (got == 0) break;
  }
  const bool ok = !std::ferror(f);
  std::size_t used = out.size();
  out.resize(total);
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    const std::size_t n = i + 1 == blocks.size() ? last : kBlock;
    std::memcpy(out.data() + used, blocks[i].get(), n);
    used += n;
  }
  return ok;
}

std::string read_all(const std::string& path, std::size_t max) {
  std::string data;
  if (is_stdio(path)) {
    std::cout.flush();
    if (!read_blocks(stdin, data, "<stdin>", max))
      throw InputError("<stdin>: read error: " + std::string(std::strerror(errno)));
    return data;
  }
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError(path + ": cannot open: is a directory");
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw InputError(path + ": cannot open: " + std::strerror(errno));
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> closer(f, &std::fclose);
  // A regular file is read in one go into a buffer of its size; the loop still catches growth.
  const auto size = fs::file_size(path, ec);
  if (!ec && size > max) too_large(path, max, std::to_string(size) + " bytes");
  std::size_t used = 0;
  if (!ec && size > 0) {
    data.resize(static_cast<std::size_t>(size));
    used = std::fread(data.data(), 1, data.size(), f);
    data.resize(used);
  }
  bool ok = !std::ferror(f);
  if (ok) {
    const int c = std::fgetc(f);  // more than stat said (growing file, /dev/stdin, a pipe)?
    if (c != EOF) {
      std::ungetc(c, f);
      ok = read_blocks(f, data, path, max);
    } else {
      ok = !std::ferror(f);
    }
  }
  const int err = errno;
  if (!ok) throw InputError(path + ": read error: " + std::strerror(err));
  return data;
}

std::string read_all(std::istream& in, const std::string& name, std::size_t max) {
  std::string out;
  char buf[1 << 16];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) {
    if (out.size() + static_cast<std::size_t>(in.gcount()) > max) too_large(name, max, "a stream read past it");
    out.append(buf, static_cast<std::size_t>(in.gcount()));
  }
  if (in.bad()) throw InputError(name + ": read error");
  return out;
}

// The stdout body held in memory until the writer succeeded: a list of fixed 1 MiB blocks, so that
// growing never copies what was written (an ostringstream doubled and copied its buffer, and the
// fresh pages of every copy cost a page fault each).
class ChunkBuffer : public std::streambuf {
 public:
  bool write_to(std::FILE* f) {
    for (std::size_t i = 0; i < blocks_.size(); ++i) {
      const std::size_t n = i + 1 == blocks_.size() ? static_cast<std::size_t>(pptr() - pbase()) : kBlock;
      if (std::fwrite(blocks_[i].get(), 1, n, f) != n) return false;
    }
    return std::fflush(f) == 0;
  }

 protected:
  int_type overflow(int_type ch) override {
    if (traits_type::eq_int_type(ch, traits_type::eof())) return traits_type::not_eof(ch);
    if (pptr() == epptr()) next_block();
    *pptr() = traits_type::to_char_type(ch);
    pbump(1);
    return ch;
  }
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    std::streamsize done = 0;
    while (done < n) {
      if (pptr() == epptr()) next_block();
      const std::streamsize k = std::min<std::streamsize>(n - done, epptr() - pptr());
      std::memcpy(pptr(), s + done, static_cast<std::size_t>(k));
      pbump(static_cast<int>(k));
      done += k;
    }
    return n;
  }

 private:
  static constexpr std::size_t kBlock = 1 << 20;
  void next_block() {
    blocks_.push_back(std::make_unique_for_overwrite<char[]>(kBlock));
    char* b = blocks_.back().get();
    setp(b, b + kBlock);
  }
  std::vector<std::unique_ptr<char[]>> blocks_;
};

namespace {

// Temporaries of commits under way, for the signal handler: fixed storage, since a handler may
// only read memory that is never reallocated. A slot is published after its path is complete.
constexpr int kMaxTemps = 64;
constexpr std::size_t kMaxTempPath = 4096;
char g_temp_paths[kMaxTemps][kMaxTempPath];
std::atomic<bool> g_temp_used[kMaxTemps];
constexpr int kCleanupSignals[] = {SIGINT,  SIGTERM, SIGHUP,  SIGPIPE,   SIGQUIT, SIGALRM,
                                   SIGUSR1, SIGUSR2, SIGXCPU, SIGVTALRM, SIGPROF};

extern "C" void remove_temps_and_reraise(int sig) {
  for (int i = 0; i < kMaxTemps; ++i)
    if (g_temp_used[i].load(std::memory_order_acquire)) ::unlink(g_temp_paths[i]);
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

// Installed once, and only over the default action (a parent's SIG_IGN, e.g. nohup, is kept).
void install_cleanup_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    for (int sig : kCleanupSignals) {
      struct sigaction old {};
      if (::sigaction(sig, nullptr, &old) != 0 || old.sa_handler != SIG_DFL) continue;
      struct sigaction sa {};
      sa.sa_handler = remove_temps_and_reraise;
      sigemptyset(&sa.sa_mask);
      ::sigaction(sig, &sa, nullptr);
    }
    // Past a file size limit (ulimit -f) a write fails with EFBIG and is reported, instead of the
    // process ending by SIGXFSZ.
    struct sigaction old {};
    if (::sigaction(SIGXFSZ, nullptr, &old) == 0 && old.sa_handler == SIG_DFL) ::signal(SIGXFSZ, SIG_IGN);
  });
}

int register_temp(const std::string& path) {
  if (path.size() >= kMaxTempPath) return -1;
  install_cleanup_handlers();
  for (int i = 0; i < kMaxTemps; ++i) {
    if (g_temp_used[i].load(std::memory_order_relaxed)) continue;
    std::memcpy(g_temp_paths[i], path.c_str(), path.size() + 1);
    g_temp_used[i].store(true, std::memory_order_release);
    return i;
  }
  return -1;
}

void unregister_temp(int slot) {
  if (slot >= 0) g_temp_used[slot].store(false, std::memory_order_release);
}

enum class TargetKind { stdout_stream, device, regular };

// Output to a file descriptor through a 64 KiB buffer; a failed write is kept (ok(), error()).
class FdBuffer : public std::streambuf {
 public:
  explicit FdBuffer(int fd) : fd_(fd), buf_(std::make_unique_for_overwrite<char[]>(kSize)) { setp(buf_.get(), buf_.get() + kSize); }
  bool ok() const { return err_ == 0; }
  int error() const { return err_; }

 protected:
  int_type overflow(int_type ch) override {
    if (!drain()) return traits_type::eof();
    if (!traits_type::eq_int_type(ch, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(ch);
      pbump(1);
    }
    return traits_type::not_eof(ch);
  }
  int sync() override { return drain() ? 0 : -1; }

 private:
  static constexpr std::size_t kSize = std::size_t{1} << 16;
  bool drain() {
    const char* p = pbase();
    while (err_ == 0 && p < pptr()) {
      const ssize_t n = ::write(fd_, p, static_cast<std::size_t>(pptr() - p));
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) err_ = n < 0 ? errno : EIO;
      else p += n;
    }
    setp(buf_.get(), buf_.get() + kSize);
    return err_ == 0;
  }
  int fd_;
  std::unique_ptr<char[]> buf_;
  int err_ = 0;
};

struct Target {
  std::string path;      // as given, for messages
  std::string resolved;  // symbolic links followed
  TargetKind kind = TargetKind::regular;
  bool exists = false;
  struct stat st {};
  int fd = -1;             // regular: the file written, unnamed (O_TMPFILE) or at `tmp`
  bool anonymous = false;  // fd has no name yet: linked into place at the end
  std::string tmp;         // regular: the named temporary, renamed at the end
  int slot = -1;
  std::unique_ptr<ChunkBuffer> buffer;  // stdout and devices
  Target() = default;
  Target(Target&& o) noexcept
      : path(std::move(o.path)), resolved(std::move(o.resolved)), kind(o.kind), exists(o.exists), st(o.st), fd(o.fd),
        anonymous(o.anonymous), tmp(std::move(o.tmp)), slot(o.slot), buffer(std::move(o.buffer)) {
    o.fd = -1;
  }
  ~Target() {
    if (fd >= 0) ::close(fd);
  }
};

std::string follow_links(const std::string& path) {
  std::string p = path;
  for (int depth = 0; depth < 40; ++depth) {
    struct stat ls {};
    if (::lstat(p.c_str(), &ls) != 0 || !S_ISLNK(ls.st_mode)) return p;
    std::error_code ec;
    fs::path to = fs::read_symlink(p, ec);
    if (ec) throw InputError(path + ": cannot write: " + ec.message());
    if (to.is_relative()) to = fs::path(p).parent_path() / to;
    p = to.string();
  }
  throw InputError(path + ": cannot write: too many levels of symbolic links");
}

Target classify(const std::string& path) {
  Target t;
  t.path = path;
  if (is_stdio(path)) {
    t.kind = TargetKind::stdout_stream;
    return t;
  }
  t.resolved = follow_links(path);
  t.exists = ::stat(t.resolved.c_str(), &t.st) == 0;
  if (!t.exists) {
    std::error_code ec;
    const fs::path dir = fs::absolute(t.resolved, ec).parent_path();
    if (!fs::is_directory(dir, ec)) throw InputError(path + ": cannot write: no such directory " + dir.string());
    return t;
  }
  if (S_ISDIR(t.st.st_mode)) throw InputError(path + ": cannot write: is a directory");
  t.kind = S_ISREG(t.st.st_mode) ? TargetKind::regular : TargetKind::device;
  return t;
}

bool same_file(const struct stat& a, const struct stat& b) { return a.st_dev == b.st_dev && a.st_ino == b.st_ino; }

std::string canonical_or_self(const std::string& p) {
  std::error_code ec;
  const fs::path c = fs::weakly_canonical(fs::absolute(p, ec), ec);
  return ec ? p : c.string();
}

// Refuses a target that is an input, or the same file as an earlier target.
void check_distinct(const std::vector<Target>& targets, const std::vector<std::string>& inputs) {
  for (const auto& in : inputs) {
    struct stat si {};
    const bool have = is_stdio(in) ? ::fstat(STDIN_FILENO, &si) == 0 : ::stat(in.c_str(), &si) == 0;
    if (!have) continue;
    for (const auto& t : targets)
      if (t.exists && same_file(si, t.st))
        throw InputError(t.path + ": refusing to overwrite an input file" +
                         std::string(is_stdio(in) ? " (standard input)" : ""));
  }
  for (std::size_t i = 0; i < targets.size(); ++i)
    for (std::size_t j = 0; j < i; ++j) {
      const Target &a = targets[j], &b = targets[i];
      const bool both_stdout = a.kind == TargetKind::stdout_stream && b.kind == TargetKind::stdout_stream;
      const bool same_existing = a.exists && b.exists && same_file(a.st, b.st);
      const bool same_new = !a.exists && !b.exists && a.kind == TargetKind::regular && b.kind == TargetKind::regular &&
                            canonical_or_self(a.resolved) == canonical_or_self(b.resolved);
      if (both_stdout || same_existing || same_new)
        throw InputError(b.path + ": refusing to write two outputs to one file (also given as " +
                         display_name(a.path) + ")");
    }
}

mode_t new_file_mode() {
  const mode_t mask = ::umask(0);
  ::umask(mask);
  return 0666 & ~mask;
}

// A short name beside the target for a temporary (the target's own name may already be at the
// file system's NAME_MAX): ".fg" + 6 random characters + ".tmp".
std::string temp_template(const Target& t) {
  return (fs::absolute(t.resolved).parent_path() / ".fgXXXXXX.tmp").string();
}

// The output is written to a file without a name (O_TMPFILE) where the file system allows it, so
// that no kill, not even SIGKILL, leaves a temporary behind; else to a named temporary that the
// signal handlers remove.
void write_temp(Target& t, const OutputSet::Writer& write) {
  const fs::path dir = fs::absolute(t.resolved).parent_path();
  t.fd = ::open(dir.c_str(), O_TMPFILE | O_WRONLY | O_CLOEXEC, 0600);
  t.anonymous = t.fd >= 0;
  if (!t.anonymous) {
    std::string tmpl = temp_template(t);
    t.fd = ::mkostemps(tmpl.data(), 4, O_CLOEXEC);
    if (t.fd < 0) throw InputError(t.path + ": cannot write: " + std::strerror(errno));
    t.tmp = tmpl;
    t.slot = register_temp(t.tmp);
  }
  // The replaced file's mode and owner, else what the umask gives a new file.
  ::fchmod(t.fd, t.exists ? (t.st.st_mode & 07777) : new_file_mode());
  if (t.exists && ::geteuid() == 0 && ::fchown(t.fd, t.st.st_uid, t.st.st_gid) != 0) {
    // best effort: a file system without owners keeps root's
  }
  FdBuffer buf(t.fd);
  std::ostream out(&buf);
  write(out);
  out.flush();
  if (!out || !buf.ok())
    throw InputError(t.path + ": write failed" + (buf.ok() ? std::string() : ": " + std::string(std::strerror(buf.error()))));
}

// Links an unnamed file at `to`; false (errno set) when neither /proc nor AT_EMPTY_PATH allows it.
bool link_anonymous(int fd, const std::string& to) {
  const std::string proc = "/proc/self/fd/" + std::to_string(fd);
  if (::linkat(AT_FDCWD, proc.c_str(), AT_FDCWD, to.c_str(), AT_SYMLINK_FOLLOW) == 0) return true;
  if (errno == EEXIST) return false;
  return ::linkat(fd, "", AT_FDCWD, to.c_str(), AT_EMPTY_PATH) == 0;
}

// Gives an unnamed temporary a short name beside the target (registered for the signal handlers),
// copying it when it cannot be linked.
void name_temp(Target& t) {
  const std::string base = fs::absolute(t.resolved).parent_path() / ".fg";
  static unsigned counter = 0;
  for (int attempt = 0; attempt < 100; ++attempt) {
    const std::string name = base + std::to_string(::getpid() % 100000) + "-" + std::to_string(counter++) + ".tmp";
    t.tmp = name;
    t.slot = register_temp(t.tmp);
    if (link_anonymous(t.fd, name)) return;
    const int err = errno;
    unregister_temp(t.slot);
    t.slot = -1;
    t.tmp.clear();
    if (err != EEXIST) break;
  }
  // No way to link it: copy it into a named temporary.
  std::string tmpl = temp_template(t);
  const int out = ::mkostemps(tmpl.data(), 4, O_CLOEXEC);
  if (out < 0) throw InputError(t.path + ": cannot write: " + std::strerror(errno));
  t.tmp = tmpl;
  t.slot = register_temp(t.tmp);
  ::fchmod(out, t.exists ? (t.st.st_mode & 07777) : new_file_mode());
  char buf[1 << 16];
  off_t at = 0;
  bool ok = true;
  while (ok) {
    const ssize_t n = ::pread(t.fd, buf, sizeof buf, at);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      ok = n == 0;
      break;
    }
    at += n;
    for (ssize_t done = 0; ok && done < n;) {
      const ssize_t w = ::write(out, buf + done, static_cast<std::size_t>(n - done));
      if (w < 0 && errno == EINTR) continue;
      if (w <= 0) ok = false;
      else done += w;
    }
  }
  const int err = errno;
  ::close(out);
  if (!ok) throw InputError(t.path + ": write failed: " + std::strerror(err));
}

// Makes a written temporary the target.
void publish(Target& t) {
  if (t.anonymous) {
    // A new target: linked straight into place (fails with EEXIST if it appeared meanwhile).
    if (!t.exists && link_anonymous(t.fd, t.resolved)) return;
    name_temp(t);
  }
  std::error_code ec;
  fs::rename(t.tmp, t.resolved, ec);
  if (ec) throw InputError(t.path + ": cannot write: " + ec.message());
  unregister_temp(t.slot);
  t.tmp.clear();
  t.slot = -1;
}

void write_stream(const Target& t) {
  if (t.kind == TargetKind::stdout_stream) {
    if (!t.buffer->write_to(stdout)) throw InputError("<stdout>: write failed: " + std::string(std::strerror(errno)));
    return;
  }
  const int fd = ::open(t.resolved.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) throw InputError(t.path + ": cannot write: " + std::strerror(errno));
  std::FILE* f = ::fdopen(fd, "wb");
  if (!f) {
    ::close(fd);
    throw InputError(t.path + ": cannot write: " + std::strerror(errno));
  }
  const bool ok = t.buffer->write_to(f);
  const int err = errno;
  const bool closed = std::fclose(f) == 0;
  if (!ok || !closed) throw InputError(t.path + ": write failed: " + std::strerror(ok ? errno : err));
}

void remove_temps(std::vector<Target>& targets) {
  for (auto& t : targets) {
    if (!t.tmp.empty()) ::unlink(t.tmp.c_str());
    unregister_temp(t.slot);
    t.tmp.clear();
    t.slot = -1;
  }
}

}  // namespace

OutputSet::OutputSet(std::vector<std::string> inputs) : inputs_(std::move(inputs)) {}

void OutputSet::add(const std::string& path, Writer write) { outputs_.emplace_back(path, std::move(write)); }

void OutputSet::commit() {
  std::vector<Target> targets;
  for (const auto& [path, write] : outputs_) targets.push_back(classify(path));
  check_distinct(targets, inputs_);
  install_cleanup_handlers();
  try {
    for (std::size_t i = 0; i < targets.size(); ++i) {
      Target& t = targets[i];
      if (t.kind == TargetKind::regular) {
        write_temp(t, outputs_[i].second);
      } else {
        t.buffer = std::make_unique<ChunkBuffer>();
        std::ostream buf(t.buffer.get());
        outputs_[i].second(buf);
      }
    }
    for (const auto& t : targets)
      if (t.kind != TargetKind::regular) write_stream(t);
    for (auto& t : targets)
      if (t.kind == TargetKind::regular) publish(t);
  } catch (...) {
    remove_temps(targets);
    throw;
  }
  outputs_.clear();
}

void write_atomic(const std::string& path, const std::function<void(std::ostream&)>& write,
                  const std::vector<std::string>& inputs) {
  OutputSet out(inputs);
  out.add(path, write);
  out.commit();
}

std::optional<double> parse_double(const std::string& s) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (used == 0 || used != s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

double parse_finite(const std::string& s, const std::string& what) {
  const std::optional<double> v = parse_double(s);
  if (!v) throw InputError(what + ": not a number '" + s + "'");
  return *v;
}

std::string format_double(double v) {
  std::array<char, 64> buf{};
  auto res = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return std::string(buf.data(), res.ptr);
}

}  // namespace fg
