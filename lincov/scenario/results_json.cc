#include "lincov/scenario/results_json.h"

namespace lincov {

nlohmann::json ResultsEnvelope(std::string_view kind, std::string_view name) {
  nlohmann::json j;
  j["kind"] = std::string(kind);
  j["name"] = std::string(name);
  return j;
}

std::string DumpJson(const nlohmann::json& j) { return j.dump(2) + "\n"; }

}  // namespace lincov
