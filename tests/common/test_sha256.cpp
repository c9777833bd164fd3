// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// SHA-256 against the example digests published with FIPS 180-2 (appendix B) and NIST's
// "SHA-256 examples" (the empty message).
#include <gtest/gtest.h>

#include <string>

#include "truckmpc/common/sha256.hpp"

namespace {

TEST(Sha256, PublishedExampleDigests) {
  EXPECT_EQ(truckmpc::sha256Hex(""),
            "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(truckmpc::sha256Hex("abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  // Two blocks: the padding no longer fits in the first.
  EXPECT_EQ(truckmpc::sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(truckmpc::sha256Hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, EveryLengthAroundTheBlockBoundaryDiffers) {
  // 55, 56 and 64 bytes are the lengths where the padding changes shape.
  std::string prev;
  for (int n = 50; n <= 70; ++n) {
    const std::string d = truckmpc::sha256Hex(std::string(n, 'x'));
    EXPECT_EQ(d.size(), 64u);
    EXPECT_NE(d, prev);
    prev = d;
  }
}

}  // namespace
