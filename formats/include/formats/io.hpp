// Streams and files: `-` is stdin/stdout; outputs are written atomically.
#pragma once
#include <cstddef>
#include <functional>
#include <optional>
#include <iosfwd>
#include <string>
#include <utility>
#include <vector>

namespace fg {

// Largest input a reader takes, per file or stream: 64 MiB (a cloud of 1.2 million points with
// double normals and labels; the bundled meshes are under 3 MB). A regular file beyond it is refused
// before it is read; stdin, a pipe or a device (/dev/zero) is refused as soon as the bytes read pass
// it, so an endless stream costs at most this much memory and well under a second.
inline constexpr std::size_t kMaxInputBytes = std::size_t{64} << 20;

// The whole content of a file, or of stdin when path is "-" or empty. Binary.
// Throws InputError("<path>: cannot open: <reason>") when the file cannot be read, and
// InputError("<path>: input larger than the limit of 64 MiB ...") beyond kMaxInputBytes.
// max_bytes: a smaller limit for a format whose files are small (envelope JSON: 4 MiB).
std::string read_all(const std::string& path, std::size_t max_bytes = kMaxInputBytes);
// The same for a stream already open (`name` in messages).
std::string read_all(std::istream& in, const std::string& name, std::size_t max_bytes = kMaxInputBytes);

// Display name for messages: "<stdin>" for "-" / empty, else the path.
std::string display_name(const std::string& path);

// The outputs of one run, committed together (formats/README.md "Streams and exit codes").
//   OutputSet out({input_path, envelope_path});
//   out.add(output_path, [&](std::ostream& o) { write_csv(o, table); });
//   out.add(report_path, [&](std::ostream& o) { o << report.dump(2); });
//   out.commit();
// commit() first checks every target (nothing is written when one fails), then runs every writer
// into a buffer or a temporary file, and only when all succeeded makes them visible:
// - "-" or empty: stdout, buffered in memory and written at the end.
// - A regular file, or a path that does not exist yet: written to an unnamed file in the target's
//   folder (O_TMPFILE; where the file system has none, a temporary ".fgXXXXXX.tmp" beside the
//   target), then linked at the target (a new file) or under a short temporary name renamed over
//   it (atomic, same folder). Any name up to the file system's limit works. The new file keeps
//   the mode (and, for root, the owner) of the file it replaces; a new file gets 0666 less the
//   umask.
// - A symbolic link: followed (up to 40 levels, dangling links too) and its target written as
//   above; the link itself stays.
// - A character or block device, FIFO or socket: opened and written straight, never replaced;
//   write errors (a full device, a closed pipe) are reported.
// - A directory: refused.
// Streams (stdout, devices) are written before the renames, so a failing stream leaves no
// regular output behind. Refused (InputError, nothing written): a target that is one of
// `inputs` or another target of the same set (same device and inode; stdin "-" is compared
// through its descriptor; two "-" targets are two outputs on stdout). On any failure every
// temporary is removed and the exception propagates; SIGINT, SIGTERM, SIGHUP, SIGPIPE, SIGQUIT,
// SIGALRM, SIGUSR1, SIGUSR2, SIGXCPU, SIGVTALRM and SIGPROF during a commit remove the named
// temporaries before the process ends by that signal (a handler a parent set, or SIG_IGN, is
// kept); an unnamed one vanishes with the process, also on SIGKILL. SIGXFSZ is ignored from the
// first commit on, so that a file size limit (ulimit -f) is a failed write: InputError("<path>:
// write failed: File too large"), nothing left.
class OutputSet {
 public:
  using Writer = std::function<void(std::ostream&)>;
  explicit OutputSet(std::vector<std::string> inputs = {});
  void add(const std::string& path, Writer write);
  void commit();

 private:
  std::vector<std::string> inputs_;
  std::vector<std::pair<std::string, Writer>> outputs_;
};

// One output: OutputSet(inputs).add(path, write).commit().
void write_atomic(const std::string& path, const std::function<void(std::ostream&)>& write,
                  const std::vector<std::string>& inputs = {});

// The whole of s as a finite double (leading spaces allowed, as strtod), or nullopt.
std::optional<double> parse_double(const std::string& s);
// The same, or InputError("<what>: not a number '<s>'").
double parse_finite(const std::string& s, const std::string& what);

// Shortest text form of a double that reads back to the same value ("%.17g" fallback).
std::string format_double(double v);

}  // namespace fg
