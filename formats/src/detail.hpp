// Internal to formats/: helpers shared by the readers (not installed, not public).
#pragma once
#include <istream>
#include <string>
#include <string_view>

#include "formats/error.hpp"
#include "formats/io.hpp"

namespace fg::detail {

using fg::printable;  // formats/error.hpp

// The rest of a stream, at most kMaxInputBytes (formats/io.hpp read_all).
inline std::string read_stream(std::istream& in, const std::string& name, std::size_t max = kMaxInputBytes) {
  return fg::read_all(in, name, max);
}

}  // namespace fg::detail
