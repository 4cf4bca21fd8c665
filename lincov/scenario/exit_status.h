#pragma once
// One exit-status mapping for every command and scenario:
//   0 ok; 1 numerical failure (or a failure writing the report); 2 bad input (ConfigError,
//   BadRequest, std::invalid_argument, a bad option); 130 interrupted (SIGINT, the cancel flag).
#include <exception>
#include <string>

namespace lincov {

inline constexpr int kExitOk = 0;
inline constexpr int kExitNumerical = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitInterrupted = 130;  ///< 128 + SIGINT, as shells report it

/// What a failed command reports: its exit status and its one-line message (without the
/// "lincov: " prefix).
struct Failure {
  int status{kExitNumerical};
  std::string message;
};

/// Classifies the exception `error`. `interrupted` (the cancel flag) wins over every error but
/// bad input found before any work: an error thrown after Ctrl-C is a consequence of it.
/// `config_path` names the file in messages of a std::invalid_argument that does not name it.
Failure DescribeFailure(std::exception_ptr error, bool interrupted, const std::string& config_path);

}  // namespace lincov
