#pragma once
// The schema readers of the config toolkit: each scenario declares its schema by reading the
// YAML tree through these, so that every scenario says the same thing for the same mistake:
//   FILE:LINE:COL: KEY.PATH: expected WHAT, found WHAT     (or --set KEY: ... for an override)
// A Section is a mapping being read. Opening one (Root, SubSection, ListItem) checks that it is
// a mapping whose keys are all known (unknown: "did you mean" by optimal string alignment) and
// unique (a duplicate names the first one's line). Values: Number with a Range and its unit,
// Integer, Unsigned, Bool, String (UTF-8), Enum, List, NumberList, UpperTriangleMatrix.
//
// Example:
//   const Section top = Root(c, root);                       // keys from c.Keys("")
//   bool present = false;
//   const Section ref = SubSection(c, top, "reference", /*required=*/true, &present);
//   ReadNumber(c, ref, "altitude_km", Positive("km"), /*required=*/true, &cfg.altitude_km);
#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "lincov/config/config_text.h"
#include "lincov/config/yaml_source.h"

namespace lincov::config {

/// Allowed numbers with their unit, for "expected a number > 0 h".
struct Range {
  double lo{-std::numeric_limits<double>::infinity()};
  double hi{std::numeric_limits<double>::infinity()};
  bool lo_open{false};
  bool hi_open{false};
  std::string unit;  ///< "" or e.g. "km"
  std::string note;  ///< explanation appended to the expected text, or ""

  bool Contains(double x) const {
    return (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi);
  }
  /// "KIND in [lo, hi) UNIT (NOTE)", "KIND > lo UNIT", ... with kind e.g. "a number".
  std::string Text(const char* kind) const;
};

/// (0, inf) unit.
Range Positive(std::string unit, std::string note = "");
/// [0, inf) unit.
Range NonNegative(std::string unit, std::string note = "");
/// lo..hi, each end open or closed.
Range Between(double lo, bool lo_open, double hi, bool hi_open, std::string unit,
              std::string note = "");

/// A mapping being read: node, its path, and where to point for a missing key.
struct Section {
  YAML::Node node;
  std::string path;
  YAML::Mark mark;  ///< position of the section's key (or list entry) in the file
};

/// Position of node `n`, or `fallback` if it has none (absent or created by an override).
YAML::Mark MarkOf(const YAML::Node& n, const YAML::Mark& fallback);

/// Position of `key`'s key node in mapping `map` (for pointing at "reference:" itself).
YAML::Mark KeyMark(const YAML::Node& map, const std::string& key);

/// Checks that `n` is a mapping whose keys are all scalars, known (`known`), and unique.
void CheckMap(const Context& c, const YAML::Node& n, const std::string& path,
              const YAML::Mark& mark, const std::vector<std::string>& known);

/// The document's top-level mapping, checked against c.Keys("").
Section Root(const Context& c, const YAML::Node& root);

/// The value of `key` in `sec` (undefined if absent); fails if absent and required.
YAML::Node Child(const Context& c, const Section& sec, const std::string& key, bool required);

/// Sub-mapping `key` of `sec`, checked against c.Keys(its pattern); *present says whether it
/// is in the file (if not, the returned Section's node is undefined and must not be read).
Section SubSection(const Context& c, const Section& sec, const std::string& key, bool required,
                   bool* present);

/// List entry `item` at `path` ("cases[2]") as a mapping checked against c.Keys("cases[]").
Section ListItem(const Context& c, const YAML::Node& item, const std::string& path);

/// A number in `r` (plain YAML number text, not quoted, finite).
double Number(const Context& c, const YAML::Node& n, const std::string& path, const Range& r);

/// *out = the number at sec.key if present (fails if absent and required).
void ReadNumber(const Context& c, const Section& sec, const std::string& key, const Range& r,
                bool required, double* out);

/// An integer in [lo, hi] (decimal digits, not quoted): "expected an integer in [lo, hi] UNIT".
long long Integer(const Context& c, const YAML::Node& n, const std::string& path, long long lo,
                  long long hi, const std::string& unit);

/// *out = the integer at sec.key if present, in [lo, hi].
template <typename T>
void ReadInteger(const Context& c, const Section& sec, const std::string& key, long long lo,
                 long long hi, bool required, T* out) {
  const YAML::Node n = Child(c, sec, key, required);
  if (n.IsDefined()) *out = static_cast<T>(Integer(c, n, Join(sec.path, key), lo, hi, ""));
}

/// An unsigned 64-bit integer: "expected an integer in [0, 18446744073709551615]".
unsigned long long Unsigned(const Context& c, const YAML::Node& n, const std::string& path);

/// A string scalar (quoted or not, not null) in UTF-8; `what` e.g. "a name string".
std::string String(const Context& c, const YAML::Node& n, const std::string& path,
                   const char* what);

/// The message of a string that a scenario's check refused with `reason`: the reason itself if
/// it is already phrased "expected ..., found ...", else "expected EXPECTED, found 'TEXT'
/// (REASON)".
std::string CheckFailureText(const std::string& expected, const std::string& text,
                             const std::string& reason);

/// A String that check(text) accepts; check throws std::invalid_argument to refuse it (e.g. an
/// epoch outside the ephemeris: the scenario passes its time-scale conversion).
template <typename Check>
std::string CheckedString(const Context& c, const YAML::Node& n, const std::string& path,
                          const char* what, const std::string& expected, Check check) {
  const std::string s = String(c, n, path, what);
  try {
    check(s);
  } catch (const std::invalid_argument& e) {
    c.Fail(path, n.Mark(), CheckFailureText(expected, s, e.what()));
  }
  return s;
}

/// *out = the string at sec.key if present.
void ReadString(const Context& c, const Section& sec, const std::string& key, const char* what,
                bool required, std::string* out);

/// true/True/TRUE or false/False/FALSE, not quoted.
bool Bool(const Context& c, const YAML::Node& n, const std::string& path);

/// *out = the boolean at sec.key if present.
void ReadBool(const Context& c, const Section& sec, const std::string& key, bool required,
              bool* out);

/// The message of a scalar that is none of `valid`: "expected WHAT a|b|c, found X (did you
/// mean 'b'?)".
std::string EnumMismatchText(const YAML::Node& n, const std::vector<std::string>& valid,
                             const char* what);

/// The value named by scalar `n` among `names`; `what` e.g. "a body, one of".
template <typename E>
E Enum(const Context& c, const YAML::Node& n, const std::string& path,
       const std::vector<std::pair<std::string, E>>& names, const char* what) {
  std::vector<std::string> valid;
  for (const auto& p : names) valid.push_back(p.first);
  if (n.IsScalar() && !n.IsNull()) {
    for (const auto& [name, value] : names) {
      if (n.Scalar() == name) return value;
    }
  }
  c.Fail(path, n.Mark(), EnumMismatchText(n, valid, what));
}

/// One of the strings `names` (an Enum whose values are its names).
std::string Choice(const Context& c, const YAML::Node& n, const std::string& path,
                   const std::vector<std::string>& names, const char* what);

/// *out = the choice at sec.key if present.
void ReadChoice(const Context& c, const Section& sec, const std::string& key,
                const std::vector<std::string>& names, const char* what, bool required,
                std::string* out);

/// Entries of list `n` at `path`; fails if not a list, or empty when `nonempty`. `mark` is
/// where to point if `n` has no position; `what` names the entries ("cases {id, k_sigma}").
std::vector<YAML::Node> List(const Context& c, const YAML::Node& n, const std::string& path,
                             const YAML::Mark& mark, const std::string& what, bool nonempty);

/// A list of numbers each in `r`: exactly `size` of them ("expected a list of 3 numbers
/// (WHAT)"), or any non-empty count when size == 0 ("expected a non-empty list of numbers").
std::vector<double> NumberList(const Context& c, const YAML::Node& n, const std::string& path,
                               const YAML::Mark& mark, const Range& r, const std::string& what,
                               std::size_t size);

/// A symmetric size x size matrix given as the rows of its upper triangle (size, size-1, ...,
/// 1 numbers, e.g. 6-5-4-3-2-1). Values are not range-checked (the caller checks e.g. PSD).
Eigen::MatrixXd UpperTriangleMatrix(const Context& c, const YAML::Node& n, const std::string& path,
                                    const YAML::Mark& mark, int size);

}  // namespace lincov::config
