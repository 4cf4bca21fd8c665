#pragma once
// Numerical baselines: a test collects named deterministic numbers (a flat map "key" -> value)
// and compares them with a committed JSON file under tests/data/baselines/, each to a relative
// tolerance the test states. When a change of the numbers is meant, regenerate the file with
//
//   LINCOV_UPDATE_BASELINES=1 ctest --test-dir build -R <test>      (or
//   scripts/update_baselines.sh)
//
// which rewrites the file from the present results (the test then passes and says so) so that the
// change shows in the diff for review.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace lincov::testing {

using BaselineValues = std::map<std::string, double>;

inline bool UpdatingBaselines() {
  const char* v = std::getenv("LINCOV_UPDATE_BASELINES");
  return v != nullptr && std::string(v) == "1";
}

/// Compares `got` with the baseline file `path` (relative to the source root, where tests run):
/// the same keys, and |got - want| <= rel_tol * |want| for each (an exact zero must stay zero).
/// With LINCOV_UPDATE_BASELINES=1 writes `got` to the file instead.
inline ::testing::AssertionResult MatchesBaseline(const BaselineValues& got,
                                                  const std::string& path, double rel_tol) {
  if (UpdatingBaselines()) {
    nlohmann::ordered_json j = nlohmann::ordered_json::object();
    for (const auto& [k, v] : got) j[k] = v;
    std::ofstream out(path);
    out.precision(17);
    out << j.dump(1) << "\n";
    if (!out) return ::testing::AssertionFailure() << "cannot write " << path;
    std::printf("baseline %s rewritten (%zu values)\n", path.c_str(), got.size());
    return ::testing::AssertionSuccess();
  }
  std::ifstream in(path);
  if (!in) {
    return ::testing::AssertionFailure()
           << "no baseline " << path << " (create it with LINCOV_UPDATE_BASELINES=1)";
  }
  const nlohmann::json j = nlohmann::json::parse(in);
  std::ostringstream bad;
  bad.precision(17);
  int failures = 0;
  for (const auto& [k, v] : got) {
    if (!j.contains(k)) {
      bad << "  " << k << ": not in the baseline\n";
      ++failures;
      continue;
    }
    const double want = j.at(k).get<double>();
    if (!(std::abs(v - want) <= rel_tol * std::abs(want))) {  // also catches NaN
      bad << "  " << k << ": got " << v << ", baseline " << want << " (relative "
          << (v - want) / want << ", allowed " << rel_tol << ")\n";
      ++failures;
    }
  }
  for (const auto& item : j.items()) {
    if (got.count(item.key()) == 0) {
      bad << "  " << item.key() << ": in the baseline, no longer computed\n";
      ++failures;
    }
  }
  if (failures > 0) {
    return ::testing::AssertionFailure()
           << failures << " of " << got.size() << " values differ from " << path << ":\n"
           << bad.str()
           << "If the change is meant: LINCOV_UPDATE_BASELINES=1 and rerun the test, then review "
              "the diff of "
           << path;
  }
  return ::testing::AssertionSuccess();
}

}  // namespace lincov::testing
