#pragma once

// Test helpers shared by the layers' GoogleTest suites (tests only).

#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cfverify/common/error.h"

// Runs `statement` and expects a cfverify::Error with `error_code` whose message matches the
// gMock `matcher`.
#define EXPECT_CFV_ERROR(statement, error_code, matcher)             \
  do {                                                               \
    try {                                                            \
      statement;                                                     \
      ADD_FAILURE() << "expected cfverify::Error from: " #statement; \
    } catch (const ::cfverify::Error& e) {                           \
      EXPECT_EQ(e.code(), error_code) << e.what();                   \
      EXPECT_THAT(std::string(e.what()), matcher);                   \
    }                                                                \
  } while (0)
