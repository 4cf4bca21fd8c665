#include "lincov/lunar_return/config_loader.h"

#include "lincov/config/config_error.h"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "models/constants.h"
#include "models/time_scales.h"

namespace lincov {
namespace {

// --- Validation limits (not physics: bounds on what a sensible scenario file can say) ---

/// Integrator tolerances must lie in (0, kMaxIntegratorTolerance]: looser than 1e-3 the STMs
/// could not meet even the 1e-6 checks of issue 2, so such a value is a typo, not a choice.
constexpr double kMaxIntegratorTolerance = 1e-3;
/// A covariance is PSD if its smallest eigenvalue >= -kPsdRelativeTolerance * largest
/// (DESIGN.md "Covariances"; issue 7's -1e-12 x largest).
constexpr double kPsdRelativeTolerance = 1e-12;
/// Upper bound on observations per block: issue 7 stresses 4000 in all; a million guards the
/// engine's memory against a typo such as count: 1e9.
constexpr long long kMaxObservationsPerBlock = 1000000;
/// Latitude range, deg; east longitude range [-180, 360) deg (both conventions accepted).
constexpr double kMaxLatitudeDeg = 90.0;
constexpr double kMinLongitudeDeg = -180.0;
constexpr double kMaxLongitudeDeg = 360.0;
/// Pointing error sigma must be below a right angle, deg.
constexpr double kMaxPointingSigmaDeg = 90.0;
/// Vacuum perigee altitude must be below the entry altitude, or the return conic never reaches
/// the entry radius of seed 001 (6500 km), km.
constexpr double kEntryAltitudeKm = constants::kEntryRadius - constants::kRadiusEarth;
/// Number of rows of the upper triangle of a 6x6 covariance (6-5-4-3-2-1 entries).
constexpr int kStateSize = 6;
/// A scalar quoted in a message is cut to this many characters (keeps the message one line).
constexpr std::size_t kMaxQuotedChars = 60;

// --- The schema's keys, one table shared by the validator and the override walker ---
// Patterns: dotted paths with "[]" for "any list entry"; "" is the top level.
const std::map<std::string, std::vector<std::string>>& KnownKeys() {
  static const std::map<std::string, std::vector<std::string>> keys = {
      {"",
       {"scenario", "name", "reference", "dynamics", "injection", "errors", "schedule", "guidance",
        "cases", "entry"}},
      {"reference",
       {"epoch_utc", "parking_orbit_altitude_km", "tei_to_entry_h", "vacuum_perigee_altitude_km",
        "landing_latitude_deg", "landing_longitude_deg", "entry_range_angle_guess_rad"}},
      {"dynamics", {"third_bodies", "rel_tol", "abs_tol"}},
      {"injection",
       {"standard_upper", "spherical_position_sigma_km", "spherical_velocity_sigma_mps"}},
      {"errors",
       {"observation_base_sigma_arcsec", "observation_subtense_coeff", "cutoff_sigma_mps",
        "proportional_sigma", "pointing_sigma_deg", "measurement_sigma_mps"}},
      {"schedule", {"observations", "corrections"}},
      {"schedule.observations[]", {"start_h", "step_h", "count", "body"}},
      {"schedule.corrections[]", {"time_h"}},
      {"guidance", {"fls_w_update"}},
      {"cases[]", {"id", "k_sigma", "mechanization_errors", "injection"}},
      {"entry", {"samples", "seed"}},
  };
  return keys;
}

const std::vector<std::string>& Keys(const std::string& pattern) { return KnownKeys().at(pattern); }

// --- Enum names ---
const std::vector<std::pair<std::string, ObservedBody>> kBodyNames = {
    {"earth", ObservedBody::kEarth},
    {"moon", ObservedBody::kMoon},
    {"larger", ObservedBody::kLarger}};
const std::vector<std::pair<std::string, WUpdate>> kWUpdateNames = {{"c4", WUpdate::kC4},
                                                                    {"c5", WUpdate::kC5}};
const std::vector<std::pair<std::string, InjectionKind>> kInjectionNames = {
    {"standard", InjectionKind::kStandard}, {"spherical", InjectionKind::kSpherical}};
const std::vector<std::pair<std::string, std::string>> kScenarioNames = {
    {"lunar_return", "lunar_return"}};
const std::vector<std::pair<std::string, std::string>> kThirdBodyNames = {{"moon", "moon"},
                                                                          {"sun", "sun"}};

template <typename E>
std::string NameOf(const std::vector<std::pair<std::string, E>>& names, E value) {
  for (const auto& [name, v] : names) {
    if (v == value) return name;
  }
  return "?";
}

// --- Text helpers ---

// True if s is well-formed UTF-8 (RFC 3629: no overlong forms, no surrogates, <= U+10FFFF).
bool IsUtf8(const std::string& s) {
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    int n = 0;
    unsigned int cp = 0;
    if (c < 0x80) {
      ++i;
      continue;
    } else if ((c & 0xE0) == 0xC0) {
      n = 1;
      cp = c & 0x1F;
    } else if ((c & 0xF0) == 0xE0) {
      n = 2;
      cp = c & 0x0F;
    } else if ((c & 0xF8) == 0xF0) {
      n = 3;
      cp = c & 0x07;
    } else {
      return false;
    }
    if (i + static_cast<std::size_t>(n) >= s.size()) return false;  // truncated sequence
    for (int k = 1; k <= n; ++k) {
      const auto cc = static_cast<unsigned char>(s[i + k]);
      if ((cc & 0xC0) != 0x80) return false;
      cp = (cp << 6) | (cc & 0x3F);
    }
    const unsigned int min_cp[4] = {0, 0x80, 0x800, 0x10000};
    if (cp < min_cp[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
    i += static_cast<std::size_t>(n) + 1;
  }
  return true;
}

std::string Join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::string Indexed(const std::string& path, std::size_t i) {
  return fmt::format("{}[{}]", path, i);
}

/// Optimal-string-alignment edit distance (Levenshtein plus adjacent transpositions, so that
/// "k_sgima" is one edit from "k_sigma").
std::size_t EditDistance(const std::string& a, const std::string& b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1, 0));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[n][m];
}

/// The nearest of `candidates` to `word`, or "" if none is plausibly a misspelling of it
/// (distance at most max(2, a third of the word's length)).
std::string Nearest(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  for (const auto& c : candidates) {
    const std::size_t d = EditDistance(word, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  const std::size_t limit = std::max<std::size_t>(2, word.size() / 3);
  return best_d <= limit ? best : std::string();
}

std::string JoinNames(const std::vector<std::string>& names, const char* sep) {
  std::string s;
  for (std::size_t i = 0; i < names.size(); ++i) s += (i ? sep : "") + names[i];
  return s;
}

/// A scalar as it may be quoted in a one-line message.
std::string Quote(const std::string& text) {
  std::string s =
      text.size() > kMaxQuotedChars ? text.substr(0, kMaxQuotedChars - 3) + "..." : text;
  for (char& ch : s) {
    if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f) ch = '?';
  }
  return "'" + s + "'";
}

std::string UnknownKeyText(const std::string& key, const std::vector<std::string>& known) {
  const std::string near = Nearest(key, known);
  if (!near.empty()) return fmt::format("unknown key {} (did you mean '{}'?)", Quote(key), near);
  return fmt::format("unknown key {} (valid keys: {})", Quote(key), JoinNames(known, ", "));
}

bool IsQuoted(const YAML::Node& n) { return n.Tag() == "!" || n.Tag() == "tag:yaml.org,2002:str"; }

/// What a node is, for "found WHAT".
std::string Describe(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing (null)";
  if (n.IsScalar()) return (IsQuoted(n) ? "string " : "") + Quote(n.Scalar());
  if (n.IsSequence()) {
    return n.size() == 1 ? std::string("a list of 1 entry")
                         : fmt::format("a list of {} entries", n.size());
  }
  if (n.IsMap()) return "a mapping";
  return "an unknown YAML node";
}

/// Number in its shortest exact decimal form (for the dump: round trip is exact).
std::string Num(double x) { return fmt::format("{}", x); }

/// Number as a message shows it (6 significant digits).
std::string Short(double x) { return fmt::format("{:.6g}", x); }

/// Position of node `n`, or `fallback` if it has none (absent or created by an override).
YAML::Mark MarkOf(const YAML::Node& n, const YAML::Mark& fallback) {
  if (!n.IsDefined()) return fallback;
  const YAML::Mark m = n.Mark();
  return m.is_null() ? fallback : m;
}

// --- Context: where the text came from, which paths overrides replaced ---

struct OverrideRecord {
  std::string canonical_path;  ///< e.g. "schedule.corrections[2].time_h"
  std::string raw_key;         ///< as the user typed it
};

bool IsPathPrefix(const std::string& prefix, const std::string& path) {
  if (path.size() < prefix.size() || path.compare(0, prefix.size(), prefix) != 0) return false;
  return path.size() == prefix.size() || path[prefix.size()] == '.' || path[prefix.size()] == '[';
}

class Context {
 public:
  explicit Context(std::string source) : source_(std::move(source)) {}

  void AddOverride(std::string canonical, std::string raw) {
    overrides_.push_back({std::move(canonical), std::move(raw)});
  }

  /// Throws a ConfigError for the value at `path` whose node (or parent, for a missing key)
  /// is at `mark`. A path under an override is reported as "--set KEY" instead of a position.
  [[noreturn]] void Fail(const std::string& path, const YAML::Mark& mark,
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
    throw ConfigError(fmt::format("{}:{}:{}", source_, mark.line + 1, mark.column + 1), path,
                      detail);
  }

  const std::string& source() const { return source_; }

 private:
  std::string source_;
  std::vector<OverrideRecord> overrides_;
};

// --- Numeric ranges with units, for "expected a number > 0 h" ---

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
  std::string Text(const char* kind) const {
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
};

Range Positive(std::string unit, std::string note = "") {
  Range r;
  r.lo = 0.0;
  r.lo_open = true;
  r.unit = std::move(unit);
  r.note = std::move(note);
  return r;
}
Range NonNegative(std::string unit, std::string note = "") {
  Range r;
  r.lo = 0.0;
  r.unit = std::move(unit);
  r.note = std::move(note);
  return r;
}
Range Between(double lo, bool lo_open, double hi, bool hi_open, std::string unit,
              std::string note = "") {
  Range r;
  r.note = std::move(note);
  r.lo = lo;
  r.hi = hi;
  r.lo_open = lo_open;
  r.hi_open = hi_open;
  r.unit = std::move(unit);
  return r;
}

// --- Typed scalar parsing ---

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

// --- A mapping being read: node, its path, and where to point for a missing key ---

struct Section {
  YAML::Node node;
  std::string path;
  YAML::Mark mark;  ///< position of the section's key (or list entry) in the file
};

/// Checks that `n` is a mapping whose keys are all scalars, known (`known`), and unique.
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

/// Position of `key`'s key node in mapping `map` (for pointing at "reference:" itself).
YAML::Mark KeyMark(const YAML::Node& map, const std::string& key) {
  for (auto it = map.begin(); it != map.end(); ++it) {
    if (it->first.IsScalar() && it->first.Scalar() == key) return it->first.Mark();
  }
  return map.Mark();
}

/// The value of `key` in `sec` (undefined if absent); fails if absent and required.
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

/// Sub-mapping `key` of `sec`, checked against the schema pattern `pattern`.
Section SubSection(const Context& c, const Section& sec, const std::string& key,
                   const std::string& pattern, bool required, bool* present) {
  const YAML::Node v = Child(c, sec, key, required);
  Section out{v, Join(sec.path, key), KeyMark(sec.node, key)};
  *present = v.IsDefined();
  if (*present) CheckMap(c, v, out.path, out.mark, Keys(pattern));
  return out;
}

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

bool Bool(const Context& c, const YAML::Node& n, const std::string& path) {
  if (n.IsScalar() && !IsQuoted(n)) {
    const std::string& s = n.Scalar();
    if (s == "true" || s == "True" || s == "TRUE") return true;
    if (s == "false" || s == "False" || s == "FALSE") return false;
  }
  c.Fail(path, n.Mark(), "expected true or false, found " + Describe(n));
}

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
  std::string detail =
      fmt::format("expected {} {}, found {}", what, JoinNames(valid, "|"), Describe(n));
  if (n.IsScalar()) {
    const std::string near = Nearest(n.Scalar(), valid);
    if (!near.empty()) detail += fmt::format(" (did you mean '{}'?)", near);
  }
  c.Fail(path, n.Mark(), detail);
}

/// Entries of list `n` at `path`; fails if not a list, or empty when `nonempty`.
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

// --- Sections ---

ReferenceConfig ReadReference(const Context& c, const Section& sec) {
  ReferenceConfig r;
  {
    const YAML::Node n = Child(c, sec, "epoch_utc", true);
    const std::string path = Join(sec.path, "epoch_utc");
    r.epoch_utc = String(c, n, path, "an ISO 8601 UTC epoch string");
    try {
      (void)models::UtcIsoToTdbSeconds(r.epoch_utc);
    } catch (const std::invalid_argument& e) {
      // time_scales phrases a malformed epoch as "expected ..., found ..." already.
      const std::string why = OneLine(e.what());
      if (why.rfind("expected", 0) == 0) c.Fail(path, n.Mark(), why);
      c.Fail(path, n.Mark(),
             fmt::format("expected a UTC epoch YYYY-MM-DDTHH:MM:SS within ERFA's ephemeris "
                         "validity, found {} ({})",
                         Quote(r.epoch_utc), why));
    }
  }
  ReadNumber(c, sec, "parking_orbit_altitude_km", Positive("km"), true,
             &r.parking_orbit_altitude_km);
  ReadNumber(c, sec, "tei_to_entry_h", Positive("h"), true, &r.tei_to_entry_h);
  ReadNumber(c, sec, "vacuum_perigee_altitude_km",
             Between(0.0, true, kEntryAltitudeKm, true, "km", "below the entry radius"), true,
             &r.vacuum_perigee_altitude_km);
  ReadNumber(c, sec, "landing_latitude_deg",
             Between(-kMaxLatitudeDeg, false, kMaxLatitudeDeg, false, "deg"), true,
             &r.landing_latitude_deg);
  ReadNumber(c, sec, "landing_longitude_deg",
             Between(kMinLongitudeDeg, false, kMaxLongitudeDeg, true, "deg"), true,
             &r.landing_longitude_deg);
  ReadNumber(c, sec, "entry_range_angle_guess_rad", Between(0.0, true, constants::kPi, true, "rad"),
             true, &r.entry_range_angle_guess_rad);
  return r;
}

DynamicsConfig ReadDynamics(const Context& c, const Section& sec) {
  DynamicsConfig d;
  const YAML::Node tb = Child(c, sec, "third_bodies", false);
  if (tb.IsDefined()) {
    const std::string path = Join(sec.path, "third_bodies");
    d.third_bodies.clear();
    const auto items =
        List(c, tb, path, KeyMark(sec.node, "third_bodies"), "body names (moon, sun)", false);
    for (std::size_t i = 0; i < items.size(); ++i) {
      const std::string name =
          Enum(c, items[i], Indexed(path, i), kThirdBodyNames, "a third body, one of");
      if (std::find(d.third_bodies.begin(), d.third_bodies.end(), name) != d.third_bodies.end()) {
        c.Fail(Indexed(path, i), items[i].Mark(),
               fmt::format("expected each third body once, found '{}' again", name));
      }
      d.third_bodies.push_back(name);
    }
  }
  const Range tol = Between(0.0, true, kMaxIntegratorTolerance, false, "");
  ReadNumber(c, sec, "rel_tol", tol, false, &d.rel_tol);
  ReadNumber(c, sec, "abs_tol", tol, false, &d.abs_tol);
  return d;
}

InjectionConfig ReadInjection(const Context& c, const Section& sec) {
  InjectionConfig inj;
  const YAML::Node up = Child(c, sec, "standard_upper", true);
  const std::string path = Join(sec.path, "standard_upper");
  const auto rows = List(c, up, path, KeyMark(sec.node, "standard_upper"),
                         "6 rows of the upper triangle (6-5-4-3-2-1 numbers)", false);
  if (rows.size() != static_cast<std::size_t>(kStateSize)) {
    c.Fail(path, up.Mark(),
           fmt::format("expected 6 rows of the upper triangle (6-5-4-3-2-1 numbers), found {} "
                       "rows",
                       rows.size()));
  }
  Matrix6d m = Matrix6d::Zero();
  for (int i = 0; i < kStateSize; ++i) {
    const std::string row_path = Indexed(path, i);
    const std::size_t expected_len = static_cast<std::size_t>(kStateSize - i);
    const std::string what = fmt::format("{} numbers (row {} from the diagonal)", expected_len, i);
    const auto row = List(c, rows[i], row_path, up.Mark(), what, false);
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
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eig(m, Eigen::EigenvaluesOnly);
  const double smallest = eig.eigenvalues().minCoeff();
  const double largest = eig.eigenvalues().maxCoeff();
  if (smallest < -kPsdRelativeTolerance * std::abs(largest)) {
    c.Fail(path, up.Mark(),
           fmt::format("expected a positive semi-definite covariance (smallest eigenvalue >= "
                       "-{} x largest), found smallest eigenvalue {:.6g} (largest {:.6g})",
                       Short(kPsdRelativeTolerance), smallest, largest));
  }
  inj.standard = m;
  ReadNumber(c, sec, "spherical_position_sigma_km", NonNegative("km"), false,
             &inj.spherical_position_sigma_km);
  ReadNumber(c, sec, "spherical_velocity_sigma_mps", NonNegative("m/s"), false,
             &inj.spherical_velocity_sigma_mps);
  return inj;
}

ErrorConfig ReadErrors(const Context& c, const Section& sec) {
  ErrorConfig e;
  ReadNumber(c, sec, "observation_base_sigma_arcsec", NonNegative("arcsec"), false,
             &e.observation_base_sigma_arcsec);
  ReadNumber(c, sec, "observation_subtense_coeff", NonNegative(""), false,
             &e.observation_subtense_coeff);
  ReadNumber(c, sec, "cutoff_sigma_mps", NonNegative("m/s"), false, &e.cutoff_sigma_mps);
  ReadNumber(c, sec, "proportional_sigma", NonNegative("", "fraction of |v_d|"), false,
             &e.proportional_sigma);
  ReadNumber(c, sec, "pointing_sigma_deg", Between(0.0, false, kMaxPointingSigmaDeg, true, "deg"),
             false, &e.pointing_sigma_deg);
  ReadNumber(c, sec, "measurement_sigma_mps", NonNegative("m/s"), false, &e.measurement_sigma_mps);
  return e;
}

ScheduleConfig ReadSchedule(const Context& c, const Section& sec, double entry_h) {
  ScheduleConfig s;
  {
    const std::string path = Join(sec.path, "observations");
    const YAML::Node n = Child(c, sec, "observations", true);
    const auto items = List(c, n, path, KeyMark(sec.node, "observations"),
                            "observation blocks {start_h, step_h, count, body}", false);
    double previous_last_h = 0.0;
    for (std::size_t i = 0; i < items.size(); ++i) {
      const Section item{items[i], Indexed(path, i), items[i].Mark()};
      CheckMap(c, item.node, item.path, item.mark, Keys("schedule.observations[]"));
      ObservationBlock b;
      ReadNumber(c, item, "start_h", Positive("h"), true, &b.start_h);
      ReadNumber(c, item, "step_h", Positive("h"), true, &b.step_h);
      const YAML::Node count = Child(c, item, "count", true);
      b.count = static_cast<int>(
          Integer(c, count, Join(item.path, "count"), 1, kMaxObservationsPerBlock, ""));
      const YAML::Node body = Child(c, item, "body", false);
      if (body.IsDefined()) {
        b.body = Enum(c, body, Join(item.path, "body"), kBodyNames, "a body, one of");
      }
      if (i > 0 && !(b.start_h > previous_last_h)) {
        c.Fail(Join(item.path, "start_h"), item.node["start_h"].Mark(),
               fmt::format("expected observation times strictly increasing: a start after the "
                           "previous block's last observation at {} h, found {} h",
                           Short(previous_last_h), Short(b.start_h)));
      }
      const double last_h = b.start_h + (b.count - 1) * b.step_h;
      if (!(last_h < entry_h)) {
        c.Fail(item.path, item.mark,
               fmt::format("expected observations before entry (reference.tei_to_entry_h = {} "
                           "h), found the last at {} h",
                           Short(entry_h), Short(last_h)));
      }
      previous_last_h = last_h;
      s.observations.push_back(b);
    }
  }
  {
    const std::string path = Join(sec.path, "corrections");
    const YAML::Node n = Child(c, sec, "corrections", true);
    const auto items =
        List(c, n, path, KeyMark(sec.node, "corrections"), "corrections {time_h}", true);
    for (std::size_t i = 0; i < items.size(); ++i) {
      const Section item{items[i], Indexed(path, i), items[i].Mark()};
      CheckMap(c, item.node, item.path, item.mark, Keys("schedule.corrections[]"));
      CorrectionConfig corr;
      ReadNumber(c, item, "time_h", Positive("h"), true, &corr.time_h);
      const std::string tpath = Join(item.path, "time_h");
      if (i > 0 && !(corr.time_h > s.corrections.back().time_h)) {
        c.Fail(tpath, item.node["time_h"].Mark(),
               fmt::format("expected correction times strictly increasing: a time after the "
                           "previous correction at {} h, found {} h",
                           Short(s.corrections.back().time_h), Short(corr.time_h)));
      }
      if (!(corr.time_h < entry_h)) {
        c.Fail(tpath, item.node["time_h"].Mark(),
               fmt::format("expected a correction before entry (reference.tei_to_entry_h = {} "
                           "h), found {} h",
                           Short(entry_h), Short(corr.time_h)));
      }
      s.corrections.push_back(corr);
    }
  }
  return s;
}

std::vector<CaseConfig> ReadCases(const Context& c, const Section& root) {
  const YAML::Node n = Child(c, root, "cases", true);
  const auto items = List(c, n, "cases", KeyMark(root.node, "cases"),
                          "cases {id, k_sigma, mechanization_errors, injection}", true);
  std::vector<CaseConfig> cases;
  std::map<std::string, std::size_t> first_index;
  for (std::size_t i = 0; i < items.size(); ++i) {
    const Section item{items[i], Indexed("cases", i), items[i].Mark()};
    CheckMap(c, item.node, item.path, item.mark, Keys("cases[]"));
    CaseConfig cc;
    const YAML::Node id = Child(c, item, "id", true);
    const std::string id_path = Join(item.path, "id");
    cc.id = String(c, id, id_path, "a case id string");
    if (cc.id.empty()) c.Fail(id_path, id.Mark(), "expected a non-empty case id, found ''");
    const auto [pos, inserted] = first_index.emplace(cc.id, i);
    if (!inserted) {
      c.Fail(id_path, id.Mark(),
             fmt::format("expected a unique case id, found duplicate {} (first at cases[{}])",
                         Quote(cc.id), pos->second));
    }
    ReadNumber(c, item, "k_sigma", Positive("", "multiplies the injection covariance"), true,
               &cc.k_sigma);
    const YAML::Node mech = Child(c, item, "mechanization_errors", false);
    if (mech.IsDefined())
      cc.mechanization_errors = Bool(c, mech, Join(item.path, "mechanization_errors"));
    const YAML::Node inj = Child(c, item, "injection", false);
    if (inj.IsDefined()) {
      cc.injection =
          Enum(c, inj, Join(item.path, "injection"), kInjectionNames, "an injection, one of");
    }
    cases.push_back(cc);
  }
  return cases;
}

EntryConfig ReadEntry(const Context& c, const Section& sec) {
  EntryConfig e;
  const YAML::Node samples = Child(c, sec, "samples", false);
  if (samples.IsDefined()) {
    e.samples = static_cast<int>(Integer(c, samples, Join(sec.path, "samples"), 1, INT_MAX, ""));
  }
  const YAML::Node seed = Child(c, sec, "seed", false);
  if (seed.IsDefined() && !ParseUnsigned(seed, &e.seed)) {
    c.Fail(Join(sec.path, "seed"), seed.Mark(),
           fmt::format("expected an integer in [0, {}], found {}",
                       std::numeric_limits<unsigned long long>::max(), Describe(seed)));
  }
  return e;
}

ScenarioConfig Validate(const Context& c, const YAML::Node& root) {
  const Section top{root, "", root.Mark()};
  CheckMap(c, root, "", root.Mark(), Keys(""));
  ScenarioConfig cfg;
  cfg.scenario =
      Enum(c, Child(c, top, "scenario", true), "scenario", kScenarioNames, "a scenario, one of");
  const YAML::Node name = Child(c, top, "name", false);
  if (name.IsDefined()) cfg.name = String(c, name, "name", "a name string");

  bool present = false;
  const Section ref = SubSection(c, top, "reference", "reference", true, &present);
  cfg.reference = ReadReference(c, ref);
  const Section dyn = SubSection(c, top, "dynamics", "dynamics", false, &present);
  if (present) cfg.dynamics = ReadDynamics(c, dyn);
  const Section inj = SubSection(c, top, "injection", "injection", true, &present);
  cfg.injection = ReadInjection(c, inj);
  const Section err = SubSection(c, top, "errors", "errors", false, &present);
  if (present) cfg.errors = ReadErrors(c, err);
  const Section sch = SubSection(c, top, "schedule", "schedule", true, &present);
  cfg.schedule = ReadSchedule(c, sch, cfg.reference.tei_to_entry_h);
  const Section gui = SubSection(c, top, "guidance", "guidance", false, &present);
  if (present) {
    const YAML::Node w = Child(c, gui, "fls_w_update", false);
    if (w.IsDefined()) {
      cfg.guidance.fls_w_update =
          Enum(c, w, "guidance.fls_w_update", kWUpdateNames, "a W update, one of");
    }
  }
  cfg.cases = ReadCases(c, top);
  const Section ent = SubSection(c, top, "entry", "entry", false, &present);
  if (present) cfg.entry = ReadEntry(c, ent);
  return cfg;
}

// --- Overrides ---

void ApplyOverride(YAML::Node& root, const std::string& text, Context* c) {
  const auto [key, value] = SplitOverride(text);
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
    const auto known = KnownKeys().find(pattern);
    if (known == KnownKeys().end()) {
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
    for (const std::size_t idx : el.indices) {
      if (!child.IsSequence()) {
        throw ConfigError(loc, "",
                          fmt::format("expected '{}' to be a list to index with [{}], found {}",
                                      canonical, idx, Describe(child)));
      }
      if (idx >= child.size()) {
        throw ConfigError(loc, "",
                          fmt::format("expected an index below {} ('{}' has {} entries), found "
                                      "[{}]",
                                      child.size(), canonical, child.size(), idx));
      }
      YAML::Node item;
      item.reset(child[idx]);
      child.reset(item);
      canonical = Indexed(canonical, idx);
      pattern += "[]";
    }
    node.reset(child);
  }
  node = value_node;  // writes into the tree (node refers to the addressed entry)
  c->AddOverride(canonical, key);
}

// --- Dump helpers ---

void EmitNumber(YAML::Emitter& out, const char* key, double x) {
  out << YAML::Key << key << YAML::Value << Num(x);
}

}  // namespace

std::pair<std::string, std::string> SplitOverride(const std::string& key_equals_value) {
  const std::size_t eq = key_equals_value.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ConfigError("--set " + OneLine(key_equals_value), "",
                      fmt::format("expected KEY=VALUE (e.g. errors.cutoff_sigma_mps=0.05), "
                                  "found {}",
                                  Quote(key_equals_value)));
  }
  return {key_equals_value.substr(0, eq), key_equals_value.substr(eq + 1)};
}

std::vector<ConfigPathElement> ParseConfigPath(const std::string& path) {
  std::vector<ConfigPathElement> out;
  const auto fail = [&](const std::string& reason) {
    throw ConfigError("--set " + OneLine(path), "",
                      fmt::format("expected a YAML path like schedule.corrections[2].time_h, "
                                  "found {} ({})",
                                  Quote(path), reason));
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

std::vector<double> ObservationTimesH(const ScheduleConfig& schedule) {
  std::vector<double> t;
  for (const ObservationBlock& b : schedule.observations) {
    for (int k = 0; k < b.count; ++k) t.push_back(b.start_h + k * b.step_h);
  }
  return t;
}

ScenarioConfig LoadScenarioConfigFromString(const std::string& yaml_text,
                                            const std::string& source_name,
                                            const std::vector<std::string>& overrides) {
  Context c(source_name);
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    if (e.mark.is_null()) throw ConfigError(source_name, "", "YAML syntax error: " + e.msg);
    throw ConfigError(fmt::format("{}:{}:{}", source_name, e.mark.line + 1, e.mark.column + 1), "",
                      "YAML syntax error: " + e.msg);
  }
  try {
    for (const std::string& o : overrides) ApplyOverride(root, o, &c);
    ScenarioConfig cfg = Validate(c, root);
    cfg.source_path = source_name;
    return cfg;
  } catch (const YAML::Exception& e) {
    // Not expected (the validator checks node types before use); keep the one-line contract.
    throw ConfigError(source_name, "", std::string("YAML error: ") + e.what());
  }
}

ScenarioConfig LoadScenarioConfig(const std::string& path,
                                  const std::vector<std::string>& overrides) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw ConfigError(
        path, "",
        fmt::format("expected a readable YAML file, found none ({})", std::strerror(errno)));
  }
  std::ostringstream text;
  text << in.rdbuf();
  return LoadScenarioConfigFromString(text.str(), path, overrides);
}

std::string DumpScenarioConfig(const ScenarioConfig& cfg) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "scenario" << YAML::Value << YAML::DoubleQuoted << cfg.scenario;
  out << YAML::Key << "name" << YAML::Value << YAML::DoubleQuoted << cfg.name;

  const ReferenceConfig& r = cfg.reference;
  out << YAML::Key << "reference" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "epoch_utc" << YAML::Value << YAML::DoubleQuoted << r.epoch_utc;
  EmitNumber(out, "parking_orbit_altitude_km", r.parking_orbit_altitude_km);
  EmitNumber(out, "tei_to_entry_h", r.tei_to_entry_h);
  EmitNumber(out, "vacuum_perigee_altitude_km", r.vacuum_perigee_altitude_km);
  EmitNumber(out, "landing_latitude_deg", r.landing_latitude_deg);
  EmitNumber(out, "landing_longitude_deg", r.landing_longitude_deg);
  EmitNumber(out, "entry_range_angle_guess_rad", r.entry_range_angle_guess_rad);
  out << YAML::EndMap;

  out << YAML::Key << "dynamics" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "third_bodies" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (const auto& b : cfg.dynamics.third_bodies) out << b;
  out << YAML::EndSeq;
  EmitNumber(out, "rel_tol", cfg.dynamics.rel_tol);
  EmitNumber(out, "abs_tol", cfg.dynamics.abs_tol);
  out << YAML::EndMap;

  out << YAML::Key << "injection" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "standard_upper" << YAML::Value << YAML::BeginSeq;
  for (int i = 0; i < kStateSize; ++i) {
    out << YAML::Flow << YAML::BeginSeq;
    for (int j = i; j < kStateSize; ++j) out << Num(cfg.injection.standard(i, j));
    out << YAML::EndSeq;
  }
  out << YAML::EndSeq;
  EmitNumber(out, "spherical_position_sigma_km", cfg.injection.spherical_position_sigma_km);
  EmitNumber(out, "spherical_velocity_sigma_mps", cfg.injection.spherical_velocity_sigma_mps);
  out << YAML::EndMap;

  const ErrorConfig& e = cfg.errors;
  out << YAML::Key << "errors" << YAML::Value << YAML::BeginMap;
  EmitNumber(out, "observation_base_sigma_arcsec", e.observation_base_sigma_arcsec);
  EmitNumber(out, "observation_subtense_coeff", e.observation_subtense_coeff);
  EmitNumber(out, "cutoff_sigma_mps", e.cutoff_sigma_mps);
  EmitNumber(out, "proportional_sigma", e.proportional_sigma);
  EmitNumber(out, "pointing_sigma_deg", e.pointing_sigma_deg);
  EmitNumber(out, "measurement_sigma_mps", e.measurement_sigma_mps);
  out << YAML::EndMap;

  out << YAML::Key << "schedule" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "observations" << YAML::Value << YAML::BeginSeq;
  for (const ObservationBlock& b : cfg.schedule.observations) {
    out << YAML::Flow << YAML::BeginMap;
    EmitNumber(out, "start_h", b.start_h);
    EmitNumber(out, "step_h", b.step_h);
    out << YAML::Key << "count" << YAML::Value << b.count;
    out << YAML::Key << "body" << YAML::Value << NameOf(kBodyNames, b.body);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "corrections" << YAML::Value << YAML::BeginSeq;
  for (const CorrectionConfig& corr : cfg.schedule.corrections) {
    out << YAML::Flow << YAML::BeginMap;
    EmitNumber(out, "time_h", corr.time_h);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::EndMap;

  out << YAML::Key << "guidance" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "fls_w_update" << YAML::Value
      << NameOf(kWUpdateNames, cfg.guidance.fls_w_update);
  out << YAML::EndMap;

  out << YAML::Key << "cases" << YAML::Value << YAML::BeginSeq;
  for (const CaseConfig& cc : cfg.cases) {
    out << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "id" << YAML::Value << YAML::DoubleQuoted << cc.id;
    EmitNumber(out, "k_sigma", cc.k_sigma);
    out << YAML::Key << "mechanization_errors" << YAML::Value
        << (cc.mechanization_errors ? "true" : "false");
    out << YAML::Key << "injection" << YAML::Value << NameOf(kInjectionNames, cc.injection);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;

  out << YAML::Key << "entry" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "samples" << YAML::Value << cfg.entry.samples;
  out << YAML::Key << "seed" << YAML::Value << cfg.entry.seed;
  out << YAML::EndMap;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

// --- Equality ---

bool operator==(const ReferenceConfig& a, const ReferenceConfig& b) {
  return a.epoch_utc == b.epoch_utc && a.parking_orbit_altitude_km == b.parking_orbit_altitude_km &&
         a.tei_to_entry_h == b.tei_to_entry_h &&
         a.vacuum_perigee_altitude_km == b.vacuum_perigee_altitude_km &&
         a.landing_latitude_deg == b.landing_latitude_deg &&
         a.landing_longitude_deg == b.landing_longitude_deg &&
         a.entry_range_angle_guess_rad == b.entry_range_angle_guess_rad;
}
bool operator==(const DynamicsConfig& a, const DynamicsConfig& b) {
  return a.third_bodies == b.third_bodies && a.rel_tol == b.rel_tol && a.abs_tol == b.abs_tol;
}
bool operator==(const InjectionConfig& a, const InjectionConfig& b) {
  return a.standard == b.standard &&
         a.spherical_position_sigma_km == b.spherical_position_sigma_km &&
         a.spherical_velocity_sigma_mps == b.spherical_velocity_sigma_mps;
}
bool operator==(const ErrorConfig& a, const ErrorConfig& b) {
  return a.observation_base_sigma_arcsec == b.observation_base_sigma_arcsec &&
         a.observation_subtense_coeff == b.observation_subtense_coeff &&
         a.cutoff_sigma_mps == b.cutoff_sigma_mps && a.proportional_sigma == b.proportional_sigma &&
         a.pointing_sigma_deg == b.pointing_sigma_deg &&
         a.measurement_sigma_mps == b.measurement_sigma_mps;
}
bool operator==(const ObservationBlock& a, const ObservationBlock& b) {
  return a.start_h == b.start_h && a.step_h == b.step_h && a.count == b.count && a.body == b.body;
}
bool operator==(const CorrectionConfig& a, const CorrectionConfig& b) {
  return a.time_h == b.time_h;
}
bool operator==(const ScheduleConfig& a, const ScheduleConfig& b) {
  return a.observations == b.observations && a.corrections == b.corrections;
}
bool operator==(const GuidanceConfig& a, const GuidanceConfig& b) {
  return a.fls_w_update == b.fls_w_update;
}
bool operator==(const CaseConfig& a, const CaseConfig& b) {
  return a.id == b.id && a.k_sigma == b.k_sigma &&
         a.mechanization_errors == b.mechanization_errors && a.injection == b.injection;
}
bool operator==(const EntryConfig& a, const EntryConfig& b) {
  return a.samples == b.samples && a.seed == b.seed;
}
bool operator==(const ScenarioConfig& a, const ScenarioConfig& b) {
  return a.scenario == b.scenario && a.name == b.name && a.reference == b.reference &&
         a.dynamics == b.dynamics && a.injection == b.injection && a.errors == b.errors &&
         a.schedule == b.schedule && a.guidance == b.guidance && a.cases == b.cases &&
         a.entry == b.entry;
}

}  // namespace lincov
