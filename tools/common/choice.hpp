// Flag values that name one of a few choices (an enum), parsed from one table per flag:
//   opt.method = fg::cli::parse_choice("--method", s, {{"paper", FitMethod::paper}, ...});
// so that every tool says the same thing about a bad value:
//   "--method: expected paper, optimal or sphere, got 'x'" (InputError: exit 2).
#pragma once
#include <initializer_list>
#include <string>
#include <utility>

#include "formats/error.hpp"

namespace fg::cli {

template <class E>
using Choices = std::initializer_list<std::pair<const char*, E>>;

// "a, b or c": the names of a table, in its order.
template <class E>
std::string choice_names(Choices<E> table) {
  std::string s;
  std::size_t i = 0;
  for (const auto& [name, value] : table) {
    (void)value;
    s += (i == 0 ? "" : i + 1 == table.size() ? " or " : ", ") + std::string(name);
    ++i;
  }
  return s;
}

template <class E>
E parse_choice(const std::string& flag, const std::string& value, Choices<E> table) {
  for (const auto& [name, e] : table)
    if (value == name) return e;
  throw fg::InputError(flag + ": expected " + choice_names(table) + ", got '" + value + "'");
}

}  // namespace fg::cli
