// Helpers shared by the tests of core/design.
#pragma once

#include <gtest/gtest.h>

#include <functional>
#include <string>

namespace maglev::core::design::test_util {

/// Expects f() to throw an E whose message contains `fragment` (the solvers name the cause).
template <class E>
void expect_throws_with(const std::function<void()>& f, const std::string& fragment) {
  try {
    f();
    FAIL() << "expected an exception containing '" << fragment << "'";
  } catch (const E& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

}  // namespace maglev::core::design::test_util
