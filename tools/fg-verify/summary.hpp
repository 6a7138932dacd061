// fg-verify's one summary line on stderr.
#pragma once
#include <string>

#include "envelope/verify/verify_envelope.hpp"

namespace fg::verify_tool {

// "coverage 1 (complete, certified 0.98), union 1.2e-05 m^3, tightness 3.1, passage 0-1 free min ..."
std::string summary_line(const VerifyResult& res);

}  // namespace fg::verify_tool
