// test_messages.hpp — checks of error messages shared by the tests of bad
// input: a refusal must name file, table, key and reason.
#pragma once

#include <gtest/gtest.h>

#include <initializer_list>
#include <string>

namespace rubble {

// The message names what it must (file, line, table, key, reason).
inline void expect_names(const std::string& msg, std::initializer_list<std::string> parts) {
  ASSERT_FALSE(msg.empty()) << "accepted";
  for (const std::string& p : parts) {
    EXPECT_NE(msg.find(p), std::string::npos) << msg << "\nlacks: " << p;
  }
}

}  // namespace rubble
