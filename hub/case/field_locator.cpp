#include "hub/case/field_locator.hpp"

#include <utility>

namespace swashplate::cases {
namespace {

using google::protobuf::Descriptor;
using google::protobuf::FieldDescriptor;
using ParseInfoTree = google::protobuf::TextFormat::ParseInfoTree;
using ParseLocation = google::protobuf::TextFormat::ParseLocation;

SourceLocation toSource(const ParseLocation& location) {
  // protobuf counts from 0, editors and compilers from 1.
  return SourceLocation{location.line + 1, location.column + 1};
}

void collect(const Descriptor& type, const ParseInfoTree& tree, const std::string& prefix,
             FieldLocator& out) {
  for (int i = 0; i < type.field_count(); ++i) {
    const FieldDescriptor& field = *type.field(i);
    const std::string path = prefix.empty() ? field.name() : prefix + "." + field.name();
    const bool is_message = field.cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE;
    if (!field.is_repeated()) {
      // protobuf wants index -1 for singular fields (and logs DFATAL otherwise).
      const ParseLocation location = tree.GetLocation(&field, -1);
      if (location.line >= 0) out.add(path, toSource(location));
      if (is_message) {
        if (const ParseInfoTree* nested = tree.GetTreeForNested(&field, -1)) {
          collect(*field.message_type(), *nested, path, out);
        }
      }
      continue;
    }
    // List syntax (`f: [a, b]`) records one location for the whole list but one nested tree per
    // element, so walk until both run out; nearest() then falls back to the list's location.
    for (int index = 0;; ++index) {
      const ParseLocation location = tree.GetLocation(&field, index);
      const ParseInfoTree* nested = is_message ? tree.GetTreeForNested(&field, index) : nullptr;
      if (location.line < 0 && nested == nullptr) break;
      const std::string element = path + "[" + std::to_string(index) + "]";
      if (location.line >= 0) {
        if (index == 0) out.add(path, toSource(location));
        out.add(element, toSource(location));
      }
      if (nested != nullptr) collect(*field.message_type(), *nested, element, out);
    }
  }
}

}  // namespace

FieldLocator FieldLocator::fromParseInfo(const Descriptor& type, const ParseInfoTree& tree) {
  FieldLocator locator;
  collect(type, tree, "", locator);
  return locator;
}

SourceLocation FieldLocator::locate(std::string_view path) const {
  const auto found = locations_.find(path);
  return found == locations_.end() ? SourceLocation{} : found->second;
}

SourceLocation FieldLocator::nearest(std::string_view path) const {
  for (; !path.empty(); path = parentPath(path)) {
    const SourceLocation location = locate(path);
    if (location.line > 0) return location;
  }
  return {};
}

void FieldLocator::add(std::string path, SourceLocation location) {
  locations_.insert_or_assign(std::move(path), location);
}

std::string_view parentPath(std::string_view path) {
  if (!path.empty() && path.back() == ']') {
    const auto open = path.rfind('[');
    return open == std::string_view::npos ? std::string_view{} : path.substr(0, open);
  }
  const auto dot = path.rfind('.');
  return dot == std::string_view::npos ? std::string_view{} : path.substr(0, dot);
}

}  // namespace swashplate::cases
