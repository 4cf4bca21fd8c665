#include "lincov/mars_approach/mars_approach_kind.h"

#include "lincov/scenario/results_json.h"

#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "lincov/mars_approach/mars_approach.h"
#include "lincov/mars_approach/mars_approach_config.h"
#include "lincov/scenario/exit_status.h"
#include "lincov/scenario/report_writer.h"
#include "reports/atomic_file.h"

namespace lincov {
namespace {

/// The request's config (its text or file, with the --set overrides), the request's seed in
/// place of monte_carlo.seed. @throws ConfigError.
MarsApproachConfig LoadRequestConfig(const RunRequest& request) {
  const ConfigInput& in = request.config;
  MarsApproachConfig cfg = in.text
                               ? LoadMarsApproachConfigFromString(*in.text, in.path, in.overrides)
                               : LoadMarsApproachConfig(in.path, in.overrides);
  if (request.seed) cfg.seed = *request.seed;
  return cfg;
}

class MarsApproachOutput final : public ScenarioOutput {
 public:
  MarsApproachOutput(MarsApproachConfig config, MarsApproachResults results)
      : config_(std::move(config)),
        results_(std::move(results)),
        tables_(MarsApproachTables(config_, results_)) {}

  std::string Summary() const override { return reports::ToMarkdown(tables_); }
  /// Carries "kind" and "name" (MarsApproachResultsJson).
  nlohmann::json Json() const override { return MarsApproachResultsJson(config_, results_); }
  ScenarioReport Report(const ReportFormats& formats) const override {
    return MarsApproachReport(config_, results_, formats);
  }

 private:
  MarsApproachConfig config_;
  MarsApproachResults results_;
  std::vector<reports::Table> tables_;
};

class MarsApproachScenario final : public Scenario {
 public:
  std::string_view Kind() const override { return "mars_approach"; }
  std::string_view Description() const override {
    return "Mars approach guidance, Table I/II error budget (Hamer & Johnson 1972)";
  }
  /// The config always has a Monte Carlo seed (monte_carlo.seed, default 1972): --seed replaces
  /// it. There is no second config to compare, and no covariance history to export as OEM.
  bool Supports(RunOption option) const override { return option == RunOption::kSeed; }
  void Check(const RunRequest& request) const override {
    RequireSupportedOptions(*this, request);
    LoadRequestConfig(request);
  }
  std::unique_ptr<ScenarioOutput> Run(const RunRequest& request,
                                      const RunContext& context) const override {
    RequireSupportedOptions(*this, request);
    MarsApproachConfig cfg = LoadRequestConfig(request);
    CheckCancel(context.cancel);
    MarsApproachResults res = RunMarsApproach(cfg, context);
    CheckCancel(context.cancel);
    return std::make_unique<MarsApproachOutput>(std::move(cfg), std::move(res));
  }
};

}  // namespace

const Scenario& MarsApproachKind() {
  static const MarsApproachScenario kScenario;
  return kScenario;
}

}  // namespace lincov
