#include "lincov/config/schema.h"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <map>

namespace lincov::config {
namespace {

bool IsPlainNumberText(const std::string& s) {
  return !s.empty() && s.find_first_not_of("0123456789+-.eE") == std::string::npos;
}

bool ParseDouble(const YAML::Node& n, double* out) {
  if (!n.IsScalar() || IsQuoted(n) || !IsPlainNumberText(n.Scalar())) return false;
  const std::string& s = n.Scalar();
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

bool ParseInteger(const YAML::Node& n, long long* out) {
  if (!n.IsScalar() || IsQuoted(n)) return false;
  const std::string& s = n.Scalar();
  if (s.empty() || s.find_first_not_of("0123456789+-") != std::string::npos) return false;
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (end != s.c_str() + s.size() || errno == ERANGE) return false;
  *out = v;
  return true;
}

bool ParseUnsigned(const YAML::Node& n, unsigned long long* out) {
  if (!n.IsScalar() || IsQuoted(n)) return false;
  std::string s = n.Scalar();
  if (!s.empty() && s[0] == '+') s.erase(0, 1);
  if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos) return false;
  errno = 0;
  char* end = nullptr;
  const unsigned long long v = std::strtoull(s.c_str(), &end, 10);
  if (end != s.c_str() + s.size() || errno == ERANGE) return false;
  *out = v;
  return true;
}

}  // namespace

// --- Ranges ---

std::string Range::Text(const char* kind) const {
  const std::string u = unit.empty() ? "" : " " + unit;
  const std::string n = note.empty() ? "" : " (" + note + ")";
  if (std::isfinite(lo) && std::isfinite(hi)) {
    return fmt::format("{} in {}{}, {}{}{}{}", kind, lo_open ? "(" : "[", Short(lo), Short(hi),
                       hi_open ? ")" : "]", u, n);
  }
  if (std::isfinite(lo)) {
    return fmt::format("{} {} {}{}{}", kind, lo_open ? ">" : ">=", Short(lo), u, n);
  }
  if (std::isfinite(hi)) {
    return fmt::format("{} {} {}{}{}", kind, hi_open ? "<" : "<=", Short(hi), u, n);
  }
  return std::string(kind) + u + n;
}

Range Positive(std::string unit, std::string note) {
  Range r;
  r.lo = 0.0;
  r.lo_open = true;
  r.unit = std::move(unit);
  r.note = std::move(note);
  return r;
}

Range NonNegative(std::string unit, std::string note) {
  Range r;
  r.lo = 0.0;
  r.unit = std::move(unit);
  r.note = std::move(note);
  return r;
}

Range Between(double lo, bool lo_open, double hi, bool hi_open, std::string unit,
              std::string note) {
  Range r;
  r.note = std::move(note);
  r.lo = lo;
  r.hi = hi;
  r.lo_open = lo_open;
  r.hi_open = hi_open;
  r.unit = std::move(unit);
  return r;
}

// --- Sections ---

YAML::Mark MarkOf(const YAML::Node& n, const YAML::Mark& fallback) {
  if (!n.IsDefined()) return fallback;
  const YAML::Mark m = n.Mark();
  return m.is_null() ? fallback : m;
}

YAML::Mark KeyMark(const YAML::Node& map, const std::string& key) {
  for (auto it = map.begin(); it != map.end(); ++it) {
    if (it->first.IsScalar() && it->first.Scalar() == key) return it->first.Mark();
  }
  return map.Mark();
}

void CheckMap(const Context& c, const YAML::Node& n, const std::string& path,
              const YAML::Mark& mark, const std::vector<std::string>& known) {
  if (!n.IsMap()) {
    c.Fail(path, MarkOf(n, mark),
           fmt::format("expected a mapping with keys {}, found {}", JoinNames(known, ", "),
                       Describe(n)));
  }
  std::map<std::string, int> first_line;
  for (auto it = n.begin(); it != n.end(); ++it) {
    const YAML::Node k = it->first;  // a copy: it-> returns a proxy temporary
    if (!k.IsScalar()) c.Fail(path, k.Mark(), "expected a key name, found " + Describe(k));
    const std::string& name = k.Scalar();
    const std::string key_path = Join(path, name);
    if (std::find(known.begin(), known.end(), name) == known.end()) {
      c.Fail(key_path, k.Mark(), UnknownKeyText(name, known));
    }
    const auto [pos, inserted] = first_line.emplace(name, k.Mark().line);
    if (!inserted) {
      c.Fail(key_path, k.Mark(),
             fmt::format("expected each key once, found duplicate key {} (first at line {})",
                         Quote(name), pos->second + 1));
    }
  }
}

Section Root(const Context& c, const YAML::Node& root) {
  CheckMap(c, root, "", root.Mark(), c.Keys(""));
  return Section{root, "", root.Mark()};
}

YAML::Node Child(const Context& c, const Section& sec, const std::string& key, bool required) {
  const YAML::Node& map = sec.node;
  YAML::Node v = map[key];
  if (!v.IsDefined() && required) {
    c.Fail(Join(sec.path, key), sec.mark,
           fmt::format("expected required key '{}' {}, found it missing", key,
                       sec.path.empty() ? "at the top level" : "in " + sec.path));
  }
  return v;
}

Section SubSection(const Context& c, const Section& sec, const std::string& key, bool required,
                   bool* present) {
  const YAML::Node v = Child(c, sec, key, required);
  Section out{v, Join(sec.path, key), KeyMark(sec.node, key)};
  *present = v.IsDefined();
  if (*present) CheckMap(c, v, out.path, out.mark, c.Keys(PatternOf(out.path)));
  return out;
}

Section ListItem(const Context& c, const YAML::Node& item, const std::string& path) {
  const Section out{item, path, item.Mark()};
  CheckMap(c, out.node, out.path, out.mark, c.Keys(PatternOf(path)));
  return out;
}

// --- Values ---

double Number(const Context& c, const YAML::Node& n, const std::string& path, const Range& r) {
  double v = 0.0;
  if (!ParseDouble(n, &v)) {
    c.Fail(path, n.Mark(), fmt::format("expected {}, found {}", r.Text("a number"), Describe(n)));
  }
  if (!r.Contains(v)) {
    c.Fail(path, n.Mark(),
           fmt::format("expected {}, found {}{}", r.Text("a number"), n.Scalar(),
                       r.unit.empty() ? "" : " " + r.unit));
  }
  return v;
}

void ReadNumber(const Context& c, const Section& sec, const std::string& key, const Range& r,
                bool required, double* out) {
  const YAML::Node n = Child(c, sec, key, required);
  if (n.IsDefined()) *out = Number(c, n, Join(sec.path, key), r);
}

long long Integer(const Context& c, const YAML::Node& n, const std::string& path, long long lo,
                  long long hi, const std::string& unit) {
  const std::string expected =
      fmt::format("an integer in [{}, {}]{}", lo, hi, unit.empty() ? "" : " " + unit);
  long long v = 0;
  if (!ParseInteger(n, &v)) {
    c.Fail(path, n.Mark(), fmt::format("expected {}, found {}", expected, Describe(n)));
  }
  if (v < lo || v > hi) c.Fail(path, n.Mark(), fmt::format("expected {}, found {}", expected, v));
  return v;
}

unsigned long long Unsigned(const Context& c, const YAML::Node& n, const std::string& path) {
  unsigned long long v = 0;
  if (!ParseUnsigned(n, &v)) {
    c.Fail(path, n.Mark(),
           fmt::format("expected an integer in [0, {}], found {}",
                       std::numeric_limits<unsigned long long>::max(), Describe(n)));
  }
  return v;
}

std::string String(const Context& c, const YAML::Node& n, const std::string& path,
                   const char* what) {
  if (!n.IsScalar() || (n.IsNull() && !IsQuoted(n))) {
    c.Fail(path, n.Mark(), fmt::format("expected {}, found {}", what, Describe(n)));
  }
  if (!IsUtf8(n.Scalar())) {
    c.Fail(path, n.Mark(),
           fmt::format("expected {} in UTF-8, found bytes that are not UTF-8", what));
  }
  return n.Scalar();
}

std::string CheckFailureText(const std::string& expected, const std::string& text,
                             const std::string& reason) {
  const std::string why = OneLine(reason);
  if (why.rfind("expected", 0) == 0) return why;
  return fmt::format("expected {}, found {} ({})", expected, Quote(text), why);
}

void ReadString(const Context& c, const Section& sec, const std::string& key, const char* what,
                bool required, std::string* out) {
  const YAML::Node n = Child(c, sec, key, required);
  if (n.IsDefined()) *out = String(c, n, Join(sec.path, key), what);
}

bool Bool(const Context& c, const YAML::Node& n, const std::string& path) {
  if (n.IsScalar() && !IsQuoted(n)) {
    const std::string& s = n.Scalar();
    if (s == "true" || s == "True" || s == "TRUE") return true;
    if (s == "false" || s == "False" || s == "FALSE") return false;
  }
  c.Fail(path, n.Mark(), "expected true or false, found " + Describe(n));
}

void ReadBool(const Context& c, const Section& sec, const std::string& key, bool required,
              bool* out) {
  const YAML::Node n = Child(c, sec, key, required);
  if (n.IsDefined()) *out = Bool(c, n, Join(sec.path, key));
}

std::string EnumMismatchText(const YAML::Node& n, const std::vector<std::string>& valid,
                             const char* what) {
  std::string detail =
      fmt::format("expected {} {}, found {}", what, JoinNames(valid, "|"), Describe(n));
  if (n.IsScalar()) {
    const std::string near = Nearest(n.Scalar(), valid);
    if (!near.empty()) detail += fmt::format(" (did you mean '{}'?)", near);
  }
  return detail;
}

std::string Choice(const Context& c, const YAML::Node& n, const std::string& path,
                   const std::vector<std::string>& names, const char* what) {
  std::vector<std::pair<std::string, std::string>> pairs;
  for (const std::string& name : names) pairs.emplace_back(name, name);
  return Enum(c, n, path, pairs, what);
}

void ReadChoice(const Context& c, const Section& sec, const std::string& key,
                const std::vector<std::string>& names, const char* what, bool required,
                std::string* out) {
  const YAML::Node n = Child(c, sec, key, required);
  if (n.IsDefined()) *out = Choice(c, n, Join(sec.path, key), names, what);
}

std::vector<YAML::Node> List(const Context& c, const YAML::Node& n, const std::string& path,
                             const YAML::Mark& mark, const std::string& what, bool nonempty) {
  if (!n.IsSequence()) {
    c.Fail(path, MarkOf(n, mark),
           fmt::format("expected a list of {}, found {}", what, Describe(n)));
  }
  if (nonempty && n.size() == 0) {
    c.Fail(path, n.Mark(),
           fmt::format("expected a non-empty list of {}, found an empty list", what));
  }
  std::vector<YAML::Node> items;
  for (std::size_t i = 0; i < n.size(); ++i) items.push_back(n[i]);
  return items;
}

std::vector<double> NumberList(const Context& c, const YAML::Node& n, const std::string& path,
                               const YAML::Mark& mark, const Range& r, const std::string& what,
                               std::size_t size) {
  const std::string expected =
      size == 0 ? fmt::format("numbers ({})", what) : fmt::format("{} numbers ({})", size, what);
  const std::vector<YAML::Node> items = List(c, n, path, mark, expected, size == 0);
  if (size != 0 && items.size() != size) {
    c.Fail(path, n.Mark(), fmt::format("expected a list of {}, found {}", expected, Describe(n)));
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    out.push_back(Number(c, items[i], Indexed(path, i), r));
  }
  return out;
}

Eigen::MatrixXd UpperTriangleMatrix(const Context& c, const YAML::Node& n, const std::string& path,
                                    const YAML::Mark& mark, int size) {
  std::vector<std::string> lengths;
  for (int k = size; k >= 1; --k) lengths.push_back(std::to_string(k));
  const std::string rows_what =
      fmt::format("{} rows of the upper triangle ({} numbers)", size, JoinNames(lengths, "-"));
  const auto rows = List(c, n, path, mark, rows_what, false);
  if (rows.size() != static_cast<std::size_t>(size)) {
    c.Fail(path, n.Mark(), fmt::format("expected {}, found {} rows", rows_what, rows.size()));
  }
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(size, size);
  for (int i = 0; i < size; ++i) {
    const std::string row_path = Indexed(path, static_cast<std::size_t>(i));
    const std::size_t expected_len = static_cast<std::size_t>(size - i);
    const std::string what = fmt::format("{} numbers (row {} from the diagonal)", expected_len, i);
    const auto row = List(c, rows[i], row_path, n.Mark(), what, false);
    if (row.size() != expected_len) {
      c.Fail(row_path, rows[i].Mark(),
             fmt::format("expected a row of {}, found {} numbers", what, row.size()));
    }
    for (std::size_t k = 0; k < row.size(); ++k) {
      const int j = i + static_cast<int>(k);
      m(i, j) = Number(c, row[k], Indexed(row_path, k), Range{});
      m(j, i) = m(i, j);
    }
  }
  return m;
}

}  // namespace lincov::config
