/// @file expect_contains.hpp  EXPECT_CONTAINS(text, part): the unit tests' check that an error
/// message names what it must (a file, a key, what was found and what was expected).
#pragma once

#include <gtest/gtest.h>

#include <string>

/// Expect the string text to contain part; print the whole message if it does not.
#define EXPECT_CONTAINS(text, part) \
  EXPECT_NE(std::string(text).find(part), std::string::npos) << "message: " << (text)
