// libFuzzer target: the envelope JSON reader (formats/envelope_json.hpp), and the writer on what it
// accepted (a read envelope must write and read back). Read or InputError; anything else is a finding.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "formats/envelope_json.hpp"
#include "formats/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    const fg::EnvelopeFile env = fg::read_envelope(in, "fuzz.json");
    std::ostringstream out;
    fg::write_envelope(out, env);
    std::istringstream back(out.str());
    if (fg::read_envelope(back, "back.json").superellipsoids.size() != env.superellipsoids.size()) __builtin_trap();
  } catch (const fg::InputError&) {
  }
  return 0;
}
