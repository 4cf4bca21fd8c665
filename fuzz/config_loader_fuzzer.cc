// libFuzzer target for the scenario loader and the `--set` parser (issue 7, item 3).
//
// Each input is tried two ways:
//   (a) the whole input as a scenario file: LoadScenarioConfigFromString(input, "fuzz.yaml");
//   (b) the input's first line (up to the first '\n' or NUL) as one `--set KEY=VALUE` override
//       applied to the shipped configs/mclean1966.yaml (read once at start-up).
// The only exception allowed out of the loader is lincov::ConfigError (bad input, refused
// clearly). Anything else (std::out_of_range, std::invalid_argument, a YAML::Exception, ...)
// escapes LLVMFuzzerTestOneInput, std::terminate aborts, and libFuzzer reports the input.
// Invariants checked on every ConfigError (a violation aborts, with the message on stderr):
//   - what() is one line (no '\n' or '\r');
//   - what() starts with "LOCATION: ", LOCATION is location(), and LOCATION is either
//     "SOURCE", "SOURCE:LINE:COLUMN" (LINE, COLUMN decimal integers >= 1) or "--set KEY";
//   - what() goes on past "LOCATION: KEY.PATH: " to the detail (a NUL would cut it short);
// and on every accepted config (the header's round-trip promise):
//   - LoadScenarioConfigFromString(DumpScenarioConfig(cfg)) succeeds and equals cfg.
//
// The shipped config is read from $LINCOV_FUZZ_CONFIG if set, else from LINCOV_FUZZ_CONFIG_PATH
// (compiled in by fuzz/CMakeLists.txt). Run it with scripts/fuzz.sh.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "lincov/lunar_return/config_loader.h"

#ifndef LINCOV_FUZZ_CONFIG_PATH
#error "LINCOV_FUZZ_CONFIG_PATH must name configs/mclean1966.yaml (see fuzz/CMakeLists.txt)"
#endif

namespace {

/// Source names passed to the loader; an error's location must start with one of them.
constexpr char kFuzzSource[] = "fuzz.yaml";
constexpr char kShippedSource[] = "configs/mclean1966.yaml";
/// Location prefix of errors in an override (config_loader.h).
constexpr char kSetPrefix[] = "--set ";

/// Text of the shipped config, read by LLVMFuzzerInitialize.
std::string& ShippedText() {
  static std::string text;
  return text;
}

/// `text` with control characters (NUL included) shown as \xHH, for stderr.
std::string Visible(const std::string& text) {
  std::string out;
  for (const char ch : text) {
    const auto u = static_cast<unsigned char>(ch);
    if (u < 0x20 || u == 0x7f) {
      char hex[8];
      std::snprintf(hex, sizeof(hex), "\\x%02x", u);
      out += hex;
    } else {
      out += ch;
    }
  }
  return out;
}

/// Reports a broken invariant and aborts, so libFuzzer saves the input as a crash.
[[noreturn]] void Violation(const std::string& what, const std::string& detail) {
  std::fprintf(stderr, "config_loader_fuzzer: invariant broken: %s\n  %s\n", what.c_str(),
               Visible(detail).c_str());
  std::abort();
}

bool IsPositiveDecimal(const std::string& s) {
  if (s.empty() || s.size() > 18) return false;
  for (const char ch : s) {
    if (ch < '0' || ch > '9') return false;
  }
  return std::stoll(s) >= 1;
}

/// True if `location` is "SOURCE" or "SOURCE:LINE:COLUMN" with LINE, COLUMN >= 1.
bool IsFileLocation(const std::string& location, const std::string& source) {
  if (location.compare(0, source.size(), source) != 0) return false;
  const std::string rest = location.substr(source.size());
  if (rest.empty()) return true;
  if (rest[0] != ':') return false;
  const std::size_t colon = rest.find(':', 1);
  if (colon == std::string::npos) return false;
  return IsPositiveDecimal(rest.substr(1, colon - 1)) && IsPositiveDecimal(rest.substr(colon + 1));
}

/// Checks the one-line, location-first contract of ConfigError (config_loader.h).
void CheckError(const lincov::ConfigError& e, const std::string& source, bool override_allowed) {
  const std::string what = e.what();
  if (what.find_first_of("\n\r") != std::string::npos) {
    Violation("ConfigError::what() is not one line", what);
  }
  const std::string& location = e.location();
  if (what.compare(0, location.size() + 2, location + ": ") != 0) {
    Violation("ConfigError::what() does not start with \"location(): \"",
              "location() = '" + location + "', what() = '" + what + "'");
  }
  // A NUL in the location or the key path would cut what() (a C string) before the detail.
  const std::size_t prefix =
      location.size() + 2 + (e.key_path().empty() ? 0 : e.key_path().size() + 2);
  if (what.size() <= prefix) {
    Violation("ConfigError::what() is cut before its 'expected ..., found ...' detail",
              "location() = '" + location + "', key_path() = '" + e.key_path() + "', what() = '" +
                  what + "'");
  }
  const bool is_set =
      override_allowed && location.compare(0, sizeof(kSetPrefix) - 1, kSetPrefix) == 0;
  if (!is_set && !IsFileLocation(location, source)) {
    Violation(
        "ConfigError location is neither SOURCE[:LINE:COLUMN] nor --set KEY",
        "source = '" + source + "', location() = '" + location + "', what() = '" + what + "'");
  }
}

/// An accepted config must survive DumpScenarioConfig and reload unchanged.
void CheckRoundTrip(const lincov::ScenarioConfig& cfg) {
  const std::string dumped = lincov::DumpScenarioConfig(cfg);
  lincov::ScenarioConfig again;
  try {
    again = lincov::LoadScenarioConfigFromString(dumped, "dump.yaml");
  } catch (const lincov::ConfigError& e) {
    Violation("the dump of an accepted config is refused", std::string(e.what()) + "\n" + dumped);
  }
  if (again == cfg) return;
  std::string changed;
  const auto note = [&changed](bool same, const char* section) {
    if (!same) changed += std::string(changed.empty() ? "" : ", ") + section;
  };
  note(again.scenario == cfg.scenario && again.name == cfg.name, "scenario/name");
  note(again.reference == cfg.reference, "reference");
  note(again.dynamics == cfg.dynamics, "dynamics");
  note(again.injection == cfg.injection, "injection");
  note(again.errors == cfg.errors, "errors");
  note(again.schedule == cfg.schedule, "schedule");
  note(again.guidance == cfg.guidance, "guidance");
  note(again.cases == cfg.cases, "cases");
  note(again.entry == cfg.entry, "entry");
  Violation("dump and reload changed the config (" + changed + ")", dumped);
}

/// Loads `text` with `overrides`; returns normally on success or a well-formed ConfigError.
void TryLoad(const std::string& text, const std::string& source,
             const std::vector<std::string>& overrides) {
  lincov::ScenarioConfig cfg;
  try {
    cfg = lincov::LoadScenarioConfigFromString(text, source, overrides);
  } catch (const lincov::ConfigError& e) {
    CheckError(e, source, !overrides.empty());
    return;
  }
  CheckRoundTrip(cfg);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  const char* env = std::getenv("LINCOV_FUZZ_CONFIG");
  const std::string path = (env != nullptr && *env != '\0') ? env : LINCOV_FUZZ_CONFIG_PATH;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "config_loader_fuzzer: cannot read the shipped config '%s'\n",
                 path.c_str());
    std::abort();
  }
  std::ostringstream text;
  text << in.rdbuf();
  ShippedText() = text.str();
  // The overrides in (b) are only worth fuzzing on a config that loads.
  try {
    (void)lincov::LoadScenarioConfigFromString(ShippedText(), kShippedSource);
  } catch (const lincov::ConfigError& e) {
    std::fprintf(stderr, "config_loader_fuzzer: the shipped config is refused: %s\n", e.what());
    std::abort();
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  // (a) the input as a whole file.
  TryLoad(input, kFuzzSource, {});
  // (b) its first line as an override of the shipped config, cut at the first NUL: an
  // override comes from a command-line argument, which cannot hold one.
  std::string first_line = input.substr(0, input.find('\n'));
  first_line = first_line.substr(0, first_line.find('\0'));
  TryLoad(ShippedText(), kShippedSource, {first_line});
  return 0;
}
