#pragma once
// The JSON envelope every scenario's results.json shares (issue 13 item 3): the top-level keys
// "kind" (the scenario kind: lunar_return, circumlunar, mars_approach) and "name" (the config's
// name), and the one number format of every JSON file lincov writes.
//
// Example:
//   nlohmann::json j = ResultsEnvelope("circumlunar", config.name);
//   j["procedures"] = ...;
//   dir.Write("results.json", DumpJson(j));
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace lincov {

/// {"kind": kind, "name": name}: the object a scenario's results.json starts from.
nlohmann::json ResultsEnvelope(std::string_view kind, std::string_view name);

/// JSON text with a fixed number format (17 significant digits, shortest round trip; two-space
/// indent, keys sorted, a final newline) so equal results give byte-identical files.
std::string DumpJson(const nlohmann::json& j);

}  // namespace lincov
