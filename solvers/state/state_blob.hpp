// Versioned byte blobs of solver state, for checkpoints and for the restores of implicit coupling
// (go back to the start of a step and advance it again). Every server's state file is one
// (adapters/state_file.hpp): the strip, vortex-lattice and multibody servers all write them.
//
// Layout: the magic "SWSPSTAT", a kind string (length-prefixed: which model wrote it), a format
// version (u32), then the fields in write order. Numbers are stored as their 8-byte IEEE-754 bit
// patterns, little endian, so a restored double is the saved double bit for bit (no text
// round-trip) and a blob written on one host reads the same on another.
//
// Reading checks the magic, the kind and the version, and that each field is present; every
// failure throws StateBlobError naming the blob's source (a file), the byte offset, the field and
// what was expected. A blob's version changes whenever its fields change; readers refuse other
// versions instead of guessing.
#pragma once

#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace swashplate::state {

class StateBlobError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class StateBlobWriter {
 public:
  StateBlobWriter(std::string_view kind, std::uint32_t version);
  void f64(double value);
  void u64(std::uint64_t value);
  void flag(bool value);
  const std::vector<std::uint8_t>& bytes() const { return bytes_; }

 private:
  void raw(std::uint64_t value, int size);
  std::vector<std::uint8_t> bytes_;
};

class StateBlobReader {
 public:
  // Checks the header; `source` names the blob in errors (e.g. the checkpoint file).
  StateBlobReader(std::span<const std::uint8_t> bytes, std::string_view kind, std::uint32_t version,
                  std::string source);
  double f64(std::string_view field);
  std::uint64_t u64(std::string_view field);
  bool flag(std::string_view field);
  // A count of items that follow, checked against the number the reader's model has.
  std::uint64_t count(std::string_view field, std::uint64_t expected);
  void finish() const;  // throws when bytes are left over (a blob of another layout)

 private:
  std::uint64_t raw(std::string_view field, int size);
  [[noreturn]] void fail(std::string_view field, const std::string& expected) const;
  std::span<const std::uint8_t> bytes_;
  std::string source_;
  std::size_t offset_ = 0;
};

}  // namespace swashplate::state
