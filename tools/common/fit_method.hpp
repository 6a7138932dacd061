// The --method names of fg-cluster and fg-fit (one table, one message). Header only: the tools
// that include it link fg_envelope_fit; fg_common does not.
#pragma once
#include <string>

#include "choice.hpp"
#include "envelope/fit/fit_superellipsoid.hpp"

namespace fg::cli {

inline FitMethod parse_fit_method(const std::string& s) {
  return parse_choice<FitMethod>("--method", s,
                                 {{"paper", FitMethod::paper},
                                  {"optimal", FitMethod::optimal},
                                  {"sphere", FitMethod::sphere},
                                  {"mvse", FitMethod::mvse},
                                  {"mvee", FitMethod::mvee}});
}

}  // namespace fg::cli
