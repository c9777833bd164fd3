// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <cmath>

#include "truckmpc/common/types.hpp"

namespace truckmpc {
namespace {

TEST(WrapAngle, MapsIntoHalfOpenInterval) {
  EXPECT_DOUBLE_EQ(wrapAngle(0.0), 0.0);
  EXPECT_DOUBLE_EQ(wrapAngle(kPi), kPi);
  EXPECT_DOUBLE_EQ(wrapAngle(-kPi), kPi);  // (-pi, pi]: -pi maps to +pi
  EXPECT_NEAR(wrapAngle(2.0 * kPi + 0.1), 0.1, 1e-12);
  EXPECT_NEAR(wrapAngle(-2.0 * kPi - 0.1), -0.1, 1e-12);
  for (int k = -50; k <= 50; ++k) {
    const double a = 0.3 + 2.0 * kPi * k;
    EXPECT_NEAR(wrapAngle(a), 0.3, 1e-9) << k;
  }
}

}  // namespace
}  // namespace truckmpc
