// Internal to formats/: helpers shared by the readers (not installed, not public).
#pragma once
#include <istream>
#include <string>
#include <string_view>

#include "formats/error.hpp"

namespace fg::detail {

using fg::printable;  // formats/error.hpp

// The rest of a stream, read in blocks. Throws InputError("<name>: read error").
inline std::string read_stream(std::istream& in, const std::string& name) {
  std::string out;
  char buf[1 << 16];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) out.append(buf, static_cast<std::size_t>(in.gcount()));
  if (in.bad()) throw InputError(name + ": read error");
  return out;
}

}  // namespace fg::detail
