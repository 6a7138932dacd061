#include "choice.hpp"

#include <gtest/gtest.h>

namespace {

enum class Fruit { apple, pear, plum };
const fg::cli::Choices<Fruit> kFruit = {{"apple", Fruit::apple}, {"pear", Fruit::pear}, {"plum", Fruit::plum}};

TEST(Choice, ParsesEveryName) {
  EXPECT_EQ(fg::cli::parse_choice("--fruit", "apple", kFruit), Fruit::apple);
  EXPECT_EQ(fg::cli::parse_choice("--fruit", "plum", kFruit), Fruit::plum);
}

// The one message every tool prints for a bad choice (tools/tests check these lines).
TEST(Choice, BadValueNamesTheFlagAndEveryChoice) {
  try {
    fg::cli::parse_choice("--fruit", "Apple", kFruit);
    FAIL();
  } catch (const fg::InputError& e) {
    EXPECT_STREQ(e.what(), "--fruit: expected apple, pear or plum, got 'Apple'");
  }
  EXPECT_EQ(fg::cli::choice_names<Fruit>({{"a", Fruit::apple}, {"b", Fruit::pear}}), "a or b");
  EXPECT_EQ(fg::cli::choice_names<Fruit>({{"a", Fruit::apple}}), "a");
}

}  // namespace
