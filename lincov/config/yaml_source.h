#pragma once
// Where a configuration's YAML comes from: a file or a text, parsed with located syntax errors;
// command-line overrides `--set KEY=VALUE` written into the tree before validation (so they meet
// exactly the checks of the file) and remembered, so that a later error on an overridden value
// says `--set KEY: ...` instead of a file position. The Context carries both: the source name
// and the override records, plus the scenario's table of known keys (for the override walker
// and the schema readers of schema.h).
//
// Example (a scenario's loader):
//   const config::KeyTable& keys = MyKeys();  // {"", {"scenario", "a"}}, {"a", {"x", "y"}}
//   return config::LoadConfigText(text, "my.yaml", overrides, keys,
//       [](const config::Context& c, const YAML::Node& root) { return Validate(c, root); });
// Every failure is a ConfigError (config_error.h).
#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "lincov/config/config_error.h"

namespace lincov {

/// Splits "KEY=VALUE" at the first '='. VALUE may be empty (YAML null).
/// @throws ConfigError ("--set TEXT: expected KEY=VALUE, ...") if there is no '=' or no KEY.
std::pair<std::string, std::string> SplitOverride(const std::string& key_equals_value);

/// One step of a YAML path: a mapping key followed by zero or more list indices, as in
/// "corrections[2]" or "standard_upper[1][0]".
struct ConfigPathElement {
  std::string key;
  std::vector<std::size_t> indices;
};

/// Parses a dotted YAML path "a.b[2].c" (keys [A-Za-z_][A-Za-z0-9_]*, indices decimal).
/// Syntax only: whether the keys exist is checked when the override is applied.
/// @throws ConfigError ("--set PATH: expected a YAML path ..., found ...") on bad syntax.
std::vector<ConfigPathElement> ParseConfigPath(const std::string& path);

/// True if ParseConfigPath(path) would succeed; the reason goes to *why otherwise.
bool IsValidConfigPath(const std::string& path, std::string* why = nullptr);

namespace config {

/// A scenario's known keys: schema pattern -> keys of the mapping there. Patterns are dotted
/// paths with "[]" for "any list entry"; "" is the top level. A pattern absent from the table
/// has no sub-keys (a value).
using KeyTable = std::map<std::string, std::vector<std::string>>;

/// Where the text came from and which paths overrides replaced.
class Context {
 public:
  /// `keys` must outlive the Context (scenario tables are static).
  Context(std::string source, const KeyTable& keys) : source_(std::move(source)), keys_(&keys) {}

  /// Records that `canonical` ("schedule.corrections[2].time_h") was set by `--set raw`.
  void AddOverride(std::string canonical, std::string raw);

  /// Throws a ConfigError for the value at `path` whose node (or parent, for a missing key)
  /// is at `mark`. A path under an override is reported as "--set KEY" instead of a position;
  /// a null mark (the root of an empty document) as the file's start FILE:1:1.
  [[noreturn]] void Fail(const std::string& path, const YAML::Mark& mark,
                         const std::string& detail) const;

  const std::string& source() const { return source_; }
  const KeyTable& keys() const { return *keys_; }
  /// The keys at schema pattern `pattern` (std::out_of_range if the table has none: a bug).
  const std::vector<std::string>& Keys(const std::string& pattern) const {
    return keys_->at(pattern);
  }

 private:
  struct OverrideRecord {
    std::string canonical_path;  ///< e.g. "schedule.corrections[2].time_h"
    std::string raw_key;         ///< as the user typed it
  };
  std::string source_;
  const KeyTable* keys_;
  std::vector<OverrideRecord> overrides_;
};

/// The text of the file at `path`.
/// @throws ConfigError ("PATH: expected a readable YAML file, found none (REASON)").
std::string ReadConfigFile(const std::string& path);

/// The YAML tree of `text`; `source` names it in messages.
/// @throws ConfigError ("SOURCE:LINE:COL: YAML syntax error: ...").
YAML::Node ParseConfigText(const std::string& text, const std::string& source);

/// Writes override "KEY=VALUE" (VALUE parsed as YAML) into `root`, creating absent mappings on
/// the way; every key of KEY must be known to c->keys() at its place, every index must exist.
/// Records the override in *c. @throws ConfigError ("--set KEY: ...").
void ApplyOverride(YAML::Node& root, const std::string& key_equals_value, Context* c);

/// Parses `text`, applies `overrides` in order, and returns validate(context, root). A
/// yaml-cpp exception escaping the validator (not expected: readers check node types first)
/// becomes a ConfigError "SOURCE: YAML error: ..." so that the one-line contract holds.
template <typename Validate>
auto LoadConfigText(const std::string& text, const std::string& source,
                    const std::vector<std::string>& overrides, const KeyTable& keys,
                    Validate validate) {
  Context c(source, keys);
  YAML::Node root = ParseConfigText(text, source);
  try {
    for (const std::string& o : overrides) ApplyOverride(root, o, &c);
    const YAML::Node& checked = root;
    return validate(static_cast<const Context&>(c), checked);
  } catch (const YAML::Exception& e) {
    throw ConfigError(source, "", std::string("YAML error: ") + e.what());
  }
}

}  // namespace config
}  // namespace lincov
