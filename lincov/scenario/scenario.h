#pragma once
// The scenario interface: what the command line (lincov/cli) and the Python module call, the
// same way for the lunar return, the circumlunar flight and the Mars approach.
//
//   const Scenario& s = FindScenario(ScenarioKindOf(input));    // lincov/registry/registry.h
//   s.Check(request);                        // validates the config(s): ConfigError, nothing run
//   std::unique_ptr<ScenarioOutput> out = s.Run(request, context);   // in memory, no files
//   std::cout << out->Summary();
//   WriteScenarioReport("report", out->Report(formats), {...});      // report_writer.h
//
// Errors (one exit-status mapping, ExitStatusOf in exit_status.h):
//   ConfigError (lincov/config) and BadRequest: bad input, exit 2;
//   Interrupted (the context's cancel flag was seen): exit 130;
//   anything else (NumericalError, std::runtime_error ...): numerical failure, exit 1.
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "lincov/scenario/report_writer.h"

namespace lincov {

/// Where a scenario's config comes from.
struct ConfigInput {
  std::string path;                    ///< the file to read; also the name used in messages
  std::optional<std::string> text;     ///< when set, parsed instead of reading `path`
  std::vector<std::string> overrides;  ///< "KEY=VALUE" (--set), applied in order
};

/// Called from the computing threads as work advances: (stage, done, total). May be empty.
using ProgressCallback =
    std::function<void(std::string_view stage, long long done, long long total)>;

/// How a run may use the machine and how it is stopped. Results never depend on `threads`.
struct RunContext {
  int threads{1};                            ///< worker threads, >= 1
  const std::atomic<bool>* cancel{nullptr};  ///< set by SIGINT / KeyboardInterrupt
  ProgressCallback progress;                 ///< optional
  bool progress_bar{false};                  ///< draw a progress bar on stderr
};

/// The run options beyond the config that only some scenarios take.
enum class RunOption {
  kSeed,     ///< --seed: the Monte Carlo seed
  kCompare,  ///< --compare CONFIG: a second config compared with the first
  kOem,      ///< --oem FILE [--oem-case ID --oem-law fta|fls]: covariances as CCSDS OEM
};

/// The command-line spelling of an option ("--seed"), for messages.
std::string_view RunOptionName(RunOption option);

/// What `--oem` asks for (lunar return).
struct OemRequest {
  std::string path;  ///< empty: none
  std::string case_id{"1b"};
  std::string law{"fls"};  ///< "fta" or "fls"
  double step_s{600.0};    ///< state spacing, s
};

/// Everything a run is asked to do.
struct RunRequest {
  ConfigInput config;
  std::optional<std::uint64_t> seed;  ///< kSeed: replaces the config's Monte Carlo seed
  std::string compare;                ///< kCompare: path of the second config
  OemRequest oem;                     ///< kOem
};

/// A request the scenario cannot honour (an option it does not take, an unknown case id):
/// bad input, exit 2. what() is one line naming the option.
class BadRequest : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// A file written beside the report on request (e.g. --oem FILE), atomically.
struct SideFile {
  std::string path;
  std::string contents;
};

/// The in-memory result of one run.
class ScenarioOutput {
 public:
  virtual ~ScenarioOutput() = default;
  /// What `lincov run` prints on the terminal.
  virtual std::string Summary() const = 0;
  /// The results.json document; carries "kind" (the scenario kind) and "name" (the config's).
  virtual nlohmann::json Json() const = 0;
  /// Tables, figures, index.html and results.json of the report directory.
  virtual ScenarioReport Report(const ReportFormats& formats) const = 0;
  /// Files the request asked for besides the report (e.g. --oem).
  virtual std::vector<SideFile> SideFiles() const { return {}; }
};

/// One scenario kind.
class Scenario {
 public:
  virtual ~Scenario() = default;
  /// The config's `scenario:` value, e.g. "lunar_return".
  virtual std::string_view Kind() const = 0;
  /// One line for --help, e.g. "lunar return, FTA vs FLS guidance (McLean & Cicolani 1965)".
  virtual std::string_view Description() const = 0;
  /// Whether the scenario takes `option`.
  virtual bool Supports(RunOption option) const = 0;
  /// Validates the request's config(s) and options without computing anything.
  /// @throws ConfigError, BadRequest.
  virtual void Check(const RunRequest& request) const = 0;
  /// Runs the scenario in memory. @throws ConfigError, BadRequest, Interrupted, or a numerical
  /// failure (any other std::exception).
  virtual std::unique_ptr<ScenarioOutput> Run(const RunRequest& request,
                                              const RunContext& context) const = 0;
};

/// Throws BadRequest for the first option of `request` that `scenario` does not support.
void RequireSupportedOptions(const Scenario& scenario, const RunRequest& request);

/// The `scenario:` value of a config ("lunar_return" when the key is absent, or the text is not
/// a readable YAML mapping: the lunar-return loader then reports the problem with its location).
std::string ScenarioKindOf(const ConfigInput& input);

}  // namespace lincov
