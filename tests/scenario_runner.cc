#include "tests/scenario_runner.h"

#include <exception>
#include <memory>
#include <optional>

#include "lincov/registry/registry.h"
#include "lincov/scenario/exit_status.h"
#include "lincov/scenario/report_writer.h"
#include "lincov/scenario/scenario.h"
#include "reports/atomic_file.h"

namespace lincov::testing {

int RunScenario(const std::string& config, const std::vector<std::string>& overrides,
                const std::string& dir, int threads, const std::string& json_path) {
  try {
    RunRequest request;
    request.config = ConfigInput{config, std::nullopt, overrides};
    const Scenario& scenario = FindScenario(ScenarioKindOf(request.config), config);
    scenario.Check(request);
    RunContext context;
    context.threads = threads;
    const std::unique_ptr<ScenarioOutput> out = scenario.Run(request, context);
    ReportWriteOptions options;
    options.threads = threads;
    const ScenarioReport report = out->Report(options.formats);
    if (!dir.empty()) WriteScenarioReport(dir, report, options);
    if (!json_path.empty()) reports::WriteFileAtomically(json_path, report.results_json);
    return kExitOk;
  } catch (...) {
    return DescribeFailure(std::current_exception(), false, config).status;
  }
}

}  // namespace lincov::testing
