#include "lincov/config/config_error.h"

namespace lincov {

std::string OneLine(std::string s) {
  constexpr unsigned char kFirstPrintable = 0x20;
  constexpr unsigned char kDelete = 0x7f;
  for (char& ch : s) {
    const auto u = static_cast<unsigned char>(ch);
    if (u < kFirstPrintable || u == kDelete) ch = ' ';
  }
  return s;
}

ConfigError::ConfigError(const std::string& location, const std::string& key_path,
                         const std::string& detail)
    : std::runtime_error(
          OneLine(location + ": " + (key_path.empty() ? "" : key_path + ": ") + detail)),
      location_(location),
      key_path_(key_path) {}

}  // namespace lincov
