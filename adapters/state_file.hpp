// A server's checkpoint file: a state blob (solvers/state/state_blob.hpp) written whole or
// read whole. Shared by every server that implements CHECKPOINT/RESTORE (strip, vlm, multibody).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace swashplate::adapters {

// `owner` (e.g. the participant name) starts every message; std::runtime_error when the file
// cannot be written or read.
void writeStateFile(const std::filesystem::path& file, const std::vector<std::uint8_t>& bytes, const std::string& owner);
std::vector<std::uint8_t> readStateFile(const std::filesystem::path& file, const std::string& owner);

}  // namespace swashplate::adapters
