#include "formats/io.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <streambuf>

#include "formats/error.hpp"

namespace fg {
namespace fs = std::filesystem;

static bool is_stdio(const std::string& path) { return path.empty() || path == "-"; }

std::string display_name(const std::string& path) { return is_stdio(path) ? "<stdin>" : path; }

// Reads the rest of f in blocks into a string that grows geometrically (an ostringstream fed
// from rdbuf() copied its whole buffer again and again: seconds for a 50 MB cloud).
static bool read_blocks(std::FILE* f, std::string& out) {
  std::size_t used = out.size();
  if (out.size() < (1u << 16)) out.resize(1u << 16);
  while (true) {
    if (used == out.size()) out.resize(out.size() * 2);
    const std::size_t got = std::fread(out.data() + used, 1, out.size() - used, f);
    used += got;
    if (got == 0) break;
  }
  const bool ok = !std::ferror(f);
  out.resize(used);
  return ok;
}

std::string read_all(const std::string& path) {
  std::string data;
  if (is_stdio(path)) {
    std::cout.flush();
    if (!read_blocks(stdin, data)) throw InputError("<stdin>: read error: " + std::string(std::strerror(errno)));
    return data;
  }
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError(path + ": cannot open: is a directory");
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw InputError(path + ": cannot open: " + std::strerror(errno));
  // A regular file is read in one go into a buffer of its size; the loop still catches growth.
  const auto size = fs::file_size(path, ec);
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
      ok = read_blocks(f, data);
    } else {
      ok = !std::ferror(f);
    }
  }
  const int err = errno;
  std::fclose(f);
  if (!ok) throw InputError(path + ": read error: " + std::strerror(err));
  return data;
}

// The stdout body held in memory until the writer succeeded: a list of fixed 1 MiB blocks, so that
// growing never copies what was written (an ostringstream doubled and copied its buffer, and the
// fresh pages of every copy cost a page fault each; issue 5: a 6 MB fg-filter CSV).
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

void write_atomic(const std::string& path, const std::function<void(std::ostream&)>& write,
                  const std::vector<std::string>& inputs) {
  if (is_stdio(path)) {
    ChunkBuffer chunks;
    std::ostream buf(&chunks);
    write(buf);
    if (!chunks.write_to(stdout)) throw InputError("<stdout>: write failed: " + std::string(std::strerror(errno)));
    return;
  }
  std::error_code ec;
  const fs::path target = fs::absolute(path, ec);
  for (const auto& in : inputs) {
    if (is_stdio(in)) continue;
    std::error_code e1, e2;
    if (fs::exists(in, e1) && fs::exists(target, e2) && fs::equivalent(in, target, e1))
      throw InputError(path + ": refusing to overwrite an input file");
  }
  const fs::path dir = target.parent_path();
  if (!fs::is_directory(dir, ec)) throw InputError(path + ": cannot write: no such directory " + dir.string());
  std::string tmpl = (dir / ("." + target.filename().string() + ".tmpXXXXXX")).string();
  std::vector<char> name(tmpl.begin(), tmpl.end());
  name.push_back('\0');
  const int fd = ::mkstemp(name.data());
  if (fd < 0) throw InputError(path + ": cannot write: " + std::strerror(errno));
  ::close(fd);
  const std::string tmp(name.data());
  try {
    {
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      if (!out) throw InputError(path + ": cannot write: " + std::strerror(errno));
      write(out);
      out.flush();
      if (!out) throw InputError(path + ": write failed");
    }
    ::chmod(tmp.c_str(), 0644);
    std::error_code rec;
    fs::rename(tmp, target, rec);
    if (rec) throw InputError(path + ": cannot write: " + rec.message());
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
}

std::string format_double(double v) {
  std::array<char, 64> buf{};
  auto res = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return std::string(buf.data(), res.ptr);
}

}  // namespace fg
