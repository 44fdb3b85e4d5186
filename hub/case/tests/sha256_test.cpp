#include "hub/case/sha256.hpp"

#include <string>

#include <gtest/gtest.h>

namespace swashplate::cases {
namespace {

// FIPS 180-2 / NIST CAVP test vectors.
TEST(Sha256, EmptyString) {
  EXPECT_EQ(sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

TEST(Sha256, Abc) {
  EXPECT_EQ(sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(Sha256, TwoBlockMessage448Bits) {
  EXPECT_EQ(sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST(Sha256, OneMillionA) {
  EXPECT_EQ(sha256Hex(std::string(1'000'000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, IncrementalUpdatesMatchOneShot) {
  // Split points around the 55/56/64-byte padding boundaries catch buffer bookkeeping errors.
  const std::string message(200, 'q');
  for (std::size_t split : {0U, 1U, 55U, 56U, 63U, 64U, 65U, 119U, 128U, 200U}) {
    Sha256 hasher;
    hasher.update(std::string_view(message).substr(0, split));
    hasher.update(std::string_view(message).substr(split));
    EXPECT_EQ(hasher.hexDigest(), sha256Hex(message)) << "split at " << split;
  }
  for (std::size_t length : {55U, 56U, 57U, 63U, 64U}) {
    EXPECT_EQ(sha256Hex(std::string(length, 'a')).size(), 64U);
  }
}

}  // namespace
}  // namespace swashplate::cases
