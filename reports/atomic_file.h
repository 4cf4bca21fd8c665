#pragma once
// Writing report files so that a failure never leaves a half-written file or a half report.
//
// WriteFileAtomically: the contents go to a temporary file in the same directory, which is
// fsync'ed and then renamed over the target (rename(2) is atomic within a file system), and
// the directory is fsync'ed. Readers see either the old file or the new one.
//
// ReportDirectory: all files of a report are staged in a temporary sibling directory
// (".NAME.staging-XXXXXX" next to NAME); Commit() puts it in place with one atomic
// renameat2(RENAME_EXCHANGE) when NAME exists (falling back to rename-aside + rename where
// the file system does not support the exchange), then deletes the previous report.
// Without Commit() (e.g. an exception while writing), the destructor deletes the staging
// directory and NAME is untouched.
//
// Safety: Commit() replaces an existing directory only if it is empty or holds the marker
// file kReportMarker that every ReportDirectory writes, so `-o $HOME` cannot delete a home
// directory. Anything else at NAME is an error.
//
// Example:
//   WriteReportDirectory("report", [&](ReportDirectory& dir) {
//     dir.Write("tables.md", ToMarkdown(tables));
//     dir.Write("figures/fig1.svg", svg);   // sub-directories are created as needed
//   });
#include <filesystem>
#include <functional>
#include <string_view>

namespace lincov::reports {

/// Name of the marker file written into every report directory.
inline constexpr std::string_view kReportMarker = ".lincov-report";

/// Writes `contents` to `path` atomically (temporary file in the same directory, fsync,
/// rename, fsync of the directory). The file gets mode 0644. The directory must exist.
/// Throws std::filesystem::filesystem_error naming the path on any failure; the temporary
/// file is removed and the previous contents of `path` (if any) are kept.
void WriteFileAtomically(const std::filesystem::path& path, std::string_view contents);

/// Stages the files of one report and renames the whole directory into place at the end.
class ReportDirectory {
 public:
  /// Creates the staging directory next to `final_dir` (creating final_dir's parent if
  /// needed). A trailing '/' in final_dir is allowed. Throws filesystem_error on failure.
  explicit ReportDirectory(std::filesystem::path final_dir);
  /// Removes the staging directory if Commit() has not succeeded.
  ~ReportDirectory();
  ReportDirectory(const ReportDirectory&) = delete;
  ReportDirectory& operator=(const ReportDirectory&) = delete;

  /// Writes one file of the report. `relative` must be a relative path without ".." (e.g.
  /// "figures/fig1.svg"); parent directories are created. Throws std::invalid_argument for a
  /// bad path, filesystem_error for an I/O failure.
  void Write(const std::filesystem::path& relative, std::string_view contents);

  /// Puts the staged report in place of final_dir, replacing a previous report. Throws
  /// std::runtime_error if final_dir exists and is not an empty directory or a previous
  /// report (no marker file), filesystem_error on I/O failure; in both cases final_dir is
  /// unchanged. May be called once.
  void Commit();

  const std::filesystem::path& final_dir() const { return final_dir_; }
  const std::filesystem::path& staging_dir() const { return staging_dir_; }

 private:
  std::filesystem::path final_dir_;    // absolute, normalised
  std::filesystem::path staging_dir_;  // sibling of final_dir_
  bool committed_{false};
};

/// Creates a ReportDirectory for `final_dir`, calls fill(dir), and commits. If fill throws,
/// the exception propagates and final_dir is left as it was.
void WriteReportDirectory(const std::filesystem::path& final_dir,
                          const std::function<void(ReportDirectory&)>& fill);

}  // namespace lincov::reports
