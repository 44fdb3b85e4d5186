#include "solvers/state/state_blob.hpp"

#include <bit>
#include <string>
#include <utility>

namespace swashplate::state {

namespace {
constexpr std::string_view kMagic = "SWSPSTAT";
}  // namespace

StateBlobWriter::StateBlobWriter(std::string_view kind, std::uint32_t version) {
  bytes_.assign(kMagic.begin(), kMagic.end());
  u64(kind.size());
  bytes_.insert(bytes_.end(), kind.begin(), kind.end());
  raw(version, 4);
}

void StateBlobWriter::raw(std::uint64_t value, int size) {
  for (int i = 0; i < size; ++i) bytes_.push_back(static_cast<std::uint8_t>(value >> (8 * i)));
}

void StateBlobWriter::f64(double value) { raw(std::bit_cast<std::uint64_t>(value), 8); }
void StateBlobWriter::u64(std::uint64_t value) { raw(value, 8); }
void StateBlobWriter::flag(bool value) { raw(value ? 1 : 0, 1); }

StateBlobReader::StateBlobReader(std::span<const std::uint8_t> bytes, std::string_view kind, std::uint32_t version,
                                 std::string source)
    : bytes_(bytes), source_(std::move(source)) {
  if (bytes_.size() < kMagic.size() || std::string_view(reinterpret_cast<const char*>(bytes_.data()), kMagic.size()) != kMagic)
    fail("magic", "a swashplate state blob (starting with '" + std::string(kMagic) + "')");
  offset_ = kMagic.size();
  const std::size_t kind_at = offset_;
  const std::uint64_t length = u64("kind length");
  if (length != kind.size() || bytes_.size() - offset_ < length ||
      std::string_view(reinterpret_cast<const char*>(bytes_.data() + offset_), length) != kind) {
    offset_ = kind_at;
    fail("kind", "state of kind '" + std::string(kind) + "'");
  }
  offset_ += length;
  const std::uint64_t found = raw("version", 4);
  if (found != version)
    fail("version", "format version " + std::to_string(version) + " (found " + std::to_string(found) + ")");
}

std::uint64_t StateBlobReader::raw(std::string_view field, int size) {
  if (bytes_.size() - offset_ < static_cast<std::size_t>(size))
    fail(field, std::to_string(size) + " more bytes (the blob ends at " + std::to_string(bytes_.size()) + ")");
  std::uint64_t value = 0;
  for (int i = 0; i < size; ++i) value |= static_cast<std::uint64_t>(bytes_[offset_ + i]) << (8 * i);
  offset_ += static_cast<std::size_t>(size);
  return value;
}

double StateBlobReader::f64(std::string_view field) { return std::bit_cast<double>(raw(field, 8)); }
std::uint64_t StateBlobReader::u64(std::string_view field) { return raw(field, 8); }

bool StateBlobReader::flag(std::string_view field) {
  const std::uint64_t v = raw(field, 1);
  if (v > 1) fail(field, "a flag 0 or 1 (found " + std::to_string(v) + ")");
  return v == 1;
}

std::uint64_t StateBlobReader::count(std::string_view field, std::uint64_t expected) {
  const std::size_t at = offset_;
  const std::uint64_t n = u64(field);
  if (n != expected) {
    offset_ = at;
    fail(field, std::to_string(expected) + " (the model restoring it has that many; found " + std::to_string(n) + ")");
  }
  return n;
}

void StateBlobReader::finish() const {
  if (offset_ != bytes_.size())
    fail("end", "the end of the blob (" + std::to_string(bytes_.size() - offset_) + " bytes left over)");
}

void StateBlobReader::fail(std::string_view field, const std::string& expected) const {
  throw StateBlobError(source_ + ": byte " + std::to_string(offset_) + ", field '" + std::string(field) +
                       "': expected " + expected);
}

}  // namespace swashplate::state
