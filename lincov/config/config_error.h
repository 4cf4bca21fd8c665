#pragma once
// The one error type of bad configuration input, shared by every scenario's schema and the
// command line. what() is one printable line:
//   FILE:LINE:COLUMN: KEY.PATH: expected WHAT, found WHAT
// or, for a value that came from an override,
//   --set KEY: [KEY.PATH: ]expected WHAT, found WHAT
#include <stdexcept>
#include <string>

namespace lincov {

/// Bad user input in a scenario file or an override. what() is one line (see the file comment).
class ConfigError : public std::runtime_error {
 public:
  /// location: "FILE:LINE:COLUMN", "FILE" or "--set KEY"; key_path: YAML path such as
  /// "schedule.corrections[2].time_h" (may be empty); detail: "expected ..., found ...".
  ConfigError(const std::string& location, const std::string& key_path, const std::string& detail);
  const std::string& location() const { return location_; }
  const std::string& key_path() const { return key_path_; }

 private:
  std::string location_;
  std::string key_path_;
};

/// s with every control character (NUL, newline, ESC, DEL ...) replaced by a space, so a message
/// is one printable line whatever bytes a hand-edited (or fuzzed) file puts in a key.
std::string OneLine(std::string s);

}  // namespace lincov
