#pragma once
// Text helpers of the config toolkit: how a YAML node is described in "found WHAT", how a scalar
// is quoted (one line, at most kMaxQuotedChars), "did you mean" by optimal string alignment, the
// UTF-8 rule, and how key paths are spelt ("a.b[2].c").
#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <string>
#include <vector>

namespace lincov::config {

/// A scalar quoted in a message is cut to this many characters (keeps the message one line).
constexpr std::size_t kMaxQuotedChars = 60;

/// True if s is well-formed UTF-8 (RFC 3629: no overlong forms, no surrogates, <= U+10FFFF).
bool IsUtf8(const std::string& s);

/// "path.key", or "key" at the top level (path empty).
std::string Join(const std::string& path, const std::string& key);
/// "path[i]".
std::string Indexed(const std::string& path, std::size_t i);
/// The schema pattern of a concrete path: every list index replaced by "[]"
/// ("cases[3].id" -> "cases[].id").
std::string PatternOf(const std::string& path);
/// True if `path` is `prefix` or lies below it ("a.b" is a prefix of "a.b.c" and "a.b[2]").
bool IsPathPrefix(const std::string& prefix, const std::string& path);

/// Optimal-string-alignment edit distance (Levenshtein plus adjacent transpositions, so that
/// "k_sgima" is one edit from "k_sigma").
std::size_t EditDistance(const std::string& a, const std::string& b);

/// The nearest of `candidates` to `word` (the first of equals), or "" if none is plausibly a
/// misspelling of it (distance at most max(2, a third of the word's length)).
std::string Nearest(const std::string& word, const std::vector<std::string>& candidates);

/// names joined with sep.
std::string JoinNames(const std::vector<std::string>& names, const char* sep);

/// A scalar as it may be quoted in a one-line message: 'text', control characters as '?',
/// cut to kMaxQuotedChars.
std::string Quote(const std::string& text);

/// "unknown key 'k' (did you mean 'n'?)" or "unknown key 'k' (valid keys: a, b, c)".
std::string UnknownKeyText(const std::string& key, const std::vector<std::string>& known);

/// True if the scalar was quoted in the YAML text ("1" is a string, 1 a number).
bool IsQuoted(const YAML::Node& n);

/// What a node is, for "found WHAT": "nothing (null)", "'3'", "string '3'", "a list of 2
/// entries", "a mapping".
std::string Describe(const YAML::Node& n);

/// Number as a message shows it (6 significant digits).
std::string Short(double x);

}  // namespace lincov::config
