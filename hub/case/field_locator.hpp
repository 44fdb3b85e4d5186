#pragma once

#include <functional>
#include <map>
#include <string>
#include <string_view>

#include <google/protobuf/descriptor.h>
#include <google/protobuf/text_format.h>

namespace swashplate::cases {

struct SourceLocation {
  int line = 0;    // 1-based; 0: unknown
  int column = 0;  // 1-based; 0: unknown
  friend bool operator==(const SourceLocation&, const SourceLocation&) = default;
};

// Where each field of a parsed case was written, by field path:
//   "time", "time.dt", "participants[2]", "participants[2].name", "surfaces[0].stations[1].chord".
// A repeated field without an index ("participants") is its first occurrence.
// Flattened from protobuf's ParseInfoTree into a map so that it can be copied and moved with the case.
class FieldLocator {
 public:
  FieldLocator() = default;
  static FieldLocator fromParseInfo(const google::protobuf::Descriptor& type,
                                    const google::protobuf::TextFormat::ParseInfoTree& tree);

  // Location of exactly this path; {0, 0} when the field was not written.
  SourceLocation locate(std::string_view path) const;
  int line(std::string_view path) const { return locate(path).line; }

  // Location of the path or, when it was not written, of its closest enclosing field that was:
  // a defaulted "time.dt" is reported at the "time" block. {0, 0} when none was written.
  SourceLocation nearest(std::string_view path) const;

  void add(std::string path, SourceLocation location);
  bool empty() const { return locations_.empty(); }

 private:
  std::map<std::string, SourceLocation, std::less<>> locations_;
};

// Parent of a field path: "a[1].b" -> "a[1]" -> "a" -> "".
std::string_view parentPath(std::string_view path);

}  // namespace swashplate::cases
