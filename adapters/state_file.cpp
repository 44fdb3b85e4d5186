#include "adapters/state_file.hpp"

#include <fmt/format.h>

#include <fstream>
#include <iterator>
#include <stdexcept>

namespace swashplate::adapters {

void writeStateFile(const std::filesystem::path& file, const std::vector<std::uint8_t>& bytes, const std::string& owner) {
  std::ofstream stream(file, std::ios::binary | std::ios::trunc);
  stream.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!stream) throw std::runtime_error(fmt::format("{}: cannot write its checkpoint {}", owner, file.string()));
}

std::vector<std::uint8_t> readStateFile(const std::filesystem::path& file, const std::string& owner) {
  std::ifstream stream(file, std::ios::binary);
  if (!stream) throw std::runtime_error(fmt::format("{}: cannot read its checkpoint {}", owner, file.string()));
  return {std::istreambuf_iterator<char>(stream), std::istreambuf_iterator<char>()};
}

}  // namespace swashplate::adapters
