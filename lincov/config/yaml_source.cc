#include "lincov/config/yaml_source.h"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "lincov/config/config_text.h"

namespace lincov {

std::pair<std::string, std::string> SplitOverride(const std::string& key_equals_value) {
  const std::size_t eq = key_equals_value.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ConfigError("--set " + OneLine(key_equals_value), "",
                      fmt::format("expected KEY=VALUE (e.g. errors.cutoff_sigma_mps=0.05), "
                                  "found {}",
                                  config::Quote(key_equals_value)));
  }
  return {key_equals_value.substr(0, eq), key_equals_value.substr(eq + 1)};
}

std::vector<ConfigPathElement> ParseConfigPath(const std::string& path) {
  std::vector<ConfigPathElement> out;
  const auto fail = [&](const std::string& reason) {
    throw ConfigError("--set " + OneLine(path), "",
                      fmt::format("expected a YAML path like schedule.corrections[2].time_h, "
                                  "found {} ({})",
                                  config::Quote(path), reason));
  };
  const auto is_start = [](char ch) {
    return (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || ch == '_';
  };
  const auto is_digit = [](char ch) { return ch >= '0' && ch <= '9'; };
  // Indices beyond 9 digits are certainly out of range; refusing them avoids overflow.
  constexpr std::size_t kMaxIndexDigits = 9;
  std::size_t i = 0;
  if (path.empty()) fail("empty path");
  while (true) {
    if (i >= path.size() || !is_start(path[i])) {
      fail(fmt::format("a key must start with a letter or '_' at character {}", i + 1));
    }
    ConfigPathElement el;
    while (i < path.size() && (is_start(path[i]) || is_digit(path[i]))) el.key += path[i++];
    while (i < path.size() && path[i] == '[') {
      const std::size_t start = ++i;
      while (i < path.size() && is_digit(path[i])) ++i;
      if (i == start || i >= path.size() || path[i] != ']') {
        fail(fmt::format("expected a non-negative index and ']' at character {}", start + 1));
      }
      if (i - start > kMaxIndexDigits) fail("index too large");
      el.indices.push_back(static_cast<std::size_t>(std::stoul(path.substr(start, i - start))));
      ++i;  // ']'
    }
    out.push_back(el);
    if (i == path.size()) break;
    if (path[i] != '.') fail(fmt::format("unexpected character at {}", i + 1));
    ++i;
  }
  return out;
}

bool IsValidConfigPath(const std::string& path, std::string* why) {
  try {
    (void)ParseConfigPath(path);
    return true;
  } catch (const ConfigError& e) {
    if (why) *why = e.what();
    return false;
  }
}

namespace config {

void Context::AddOverride(std::string canonical, std::string raw) {
  overrides_.push_back({std::move(canonical), std::move(raw)});
}

void Context::Fail(const std::string& path, const YAML::Mark& mark,
                   const std::string& detail) const {
  for (auto it = overrides_.rbegin(); it != overrides_.rend(); ++it) {
    if (IsPathPrefix(it->canonical_path, path)) {
      throw ConfigError("--set " + it->raw_key, path == it->canonical_path ? "" : path, detail);
    }
  }
  if (mark.is_null()) {
    // Nodes without a position: the root of an empty document; report the file's start.
    throw ConfigError(fmt::format("{}:1:1", source_), path, detail);
  }
  throw ConfigError(fmt::format("{}:{}:{}", source_, mark.line + 1, mark.column + 1), path, detail);
}

std::string ReadConfigFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw ConfigError(
        path, "",
        fmt::format("expected a readable YAML file, found none ({})", std::strerror(errno)));
  }
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

YAML::Node ParseConfigText(const std::string& text, const std::string& source) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    if (e.mark.is_null()) throw ConfigError(source, "", "YAML syntax error: " + e.msg);
    throw ConfigError(fmt::format("{}:{}:{}", source, e.mark.line + 1, e.mark.column + 1), "",
                      "YAML syntax error: " + e.msg);
  }
}

namespace {

/// The entry of list `child` ('canonical') at each of `indices`, or a ConfigError at `loc`.
YAML::Node Index(YAML::Node child, const std::vector<std::size_t>& indices, const std::string& loc,
                 std::string* canonical, std::string* pattern) {
  for (const std::size_t idx : indices) {
    if (!child.IsSequence()) {
      throw ConfigError(loc, "",
                        fmt::format("expected '{}' to be a list to index with [{}], found {}",
                                    *canonical, idx, Describe(child)));
    }
    if (idx >= child.size()) {
      throw ConfigError(loc, "",
                        fmt::format("expected an index below {} ('{}' has {} entries), found "
                                    "[{}]",
                                    child.size(), *canonical, child.size(), idx));
    }
    YAML::Node item;
    item.reset(child[idx]);
    child.reset(item);
    *canonical = Indexed(*canonical, idx);
    *pattern += "[]";
  }
  return child;
}

}  // namespace

void ApplyOverride(YAML::Node& root, const std::string& key_equals_value, Context* c) {
  const auto [key, value] = SplitOverride(key_equals_value);
  const std::string loc = "--set " + key;
  const std::vector<ConfigPathElement> elements = ParseConfigPath(key);
  YAML::Node value_node;
  try {
    value_node = YAML::Load(value);
  } catch (const YAML::Exception& e) {
    throw ConfigError(loc, "",
                      fmt::format("expected a YAML value, found {} ({})", Quote(value), e.msg));
  }
  if (!(root.IsMap() || root.IsNull())) {
    throw ConfigError(loc, "", "expected the file to be a mapping, found " + Describe(root));
  }
  YAML::Node node;
  node.reset(root);
  std::string pattern, canonical;
  for (const ConfigPathElement& el : elements) {
    const auto known = c->keys().find(pattern);
    if (known == c->keys().end()) {
      throw ConfigError(loc, "",
                        fmt::format("expected a path to a value, found key {} below '{}', which "
                                    "has no sub-keys",
                                    Quote(el.key), canonical));
    }
    if (!(node.IsMap() || node.IsNull() || !node.IsDefined())) {
      throw ConfigError(loc, "",
                        fmt::format("expected '{}' to be a mapping, found {}",
                                    canonical.empty() ? "the file" : canonical, Describe(node)));
    }
    const std::vector<std::string>& keys = known->second;
    if (std::find(keys.begin(), keys.end(), el.key) == keys.end()) {
      throw ConfigError(loc, "", UnknownKeyText(el.key, keys));
    }
    YAML::Node child;
    child.reset(node[el.key]);
    canonical = Join(canonical, el.key);
    pattern = Join(pattern, el.key);
    node.reset(Index(child, el.indices, loc, &canonical, &pattern));
  }
  node = value_node;  // writes into the tree (node refers to the addressed entry)
  c->AddOverride(canonical, key);
}

}  // namespace config
}  // namespace lincov
