// Checks on the InputError that bad input must raise: thrown, and saying what and where.
#pragma once

#include <gtest/gtest.h>

#include <initializer_list>
#include <string>

#include "core/error.h"

namespace matchloc::testing {

// The message of the InputError that `call` throws; a test failure (and "") when it throws none.
template <typename Call>
std::string input_error(Call&& call) {
  try {
    call();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError thrown";
  return "";
}

// `call` throws an InputError whose message contains each of `parts` (a file, a line, a cause).
template <typename Call>
void expect_input_error(Call&& call, std::initializer_list<std::string> parts) {
  const std::string message = input_error(call);
  if (message.empty()) return;
  for (const std::string& part : parts)
    EXPECT_NE(message.find(part), std::string::npos)
        << "message '" << message << "' does not contain '" << part << "'";
}

}  // namespace matchloc::testing
