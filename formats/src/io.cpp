#include "formats/io.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "formats/error.hpp"

namespace fg {
namespace fs = std::filesystem;

static bool is_stdio(const std::string& path) { return path.empty() || path == "-"; }

std::string display_name(const std::string& path) { return is_stdio(path) ? "<stdin>" : path; }

std::string read_all(const std::string& path) {
  if (is_stdio(path)) {
    std::ostringstream ss;
    ss << std::cin.rdbuf();
    return ss.str();
  }
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError(path + ": cannot open: is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open: " + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path + ": read error");
  return ss.str();
}

void write_atomic(const std::string& path, const std::function<void(std::ostream&)>& write,
                  const std::vector<std::string>& inputs) {
  if (is_stdio(path)) {
    std::ostringstream buf(std::ios::binary);
    write(buf);
    const std::string s = buf.str();
    if (std::fwrite(s.data(), 1, s.size(), stdout) != s.size() || std::fflush(stdout) != 0)
      throw InputError("<stdout>: write failed: " + std::string(std::strerror(errno)));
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
