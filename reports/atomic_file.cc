#include "reports/atomic_file.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>  // renameat2, RENAME_EXCHANGE (glibc >= 2.28)
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

namespace lincov::reports {
namespace fs = std::filesystem;
namespace {

constexpr mode_t kFileMode = 0644;  // rw-r--r--: report files are meant to be shared
constexpr fs::perms kDirPerms = fs::perms::owner_all | fs::perms::group_read |
                                fs::perms::group_exec | fs::perms::others_read |
                                fs::perms::others_exec;  // 0755, as mkdir with umask 022
constexpr std::string_view kMarkerText =
    "This directory was written by lincov; the next run into it replaces it as a whole.\n";

[[noreturn]] void ThrowErrno(const std::string& what, const fs::path& path, int err) {
  throw fs::filesystem_error(what, path, std::error_code(err, std::generic_category()));
}

fs::path DirectoryOf(const fs::path& path) {
  fs::path dir = path.parent_path();
  return dir.empty() ? fs::path(".") : dir;
}

// Best effort: makes a rename or a new file in `dir` durable. Some file systems refuse fsync
// on directories (EINVAL); only a real I/O error is reported.
void FsyncDirectory(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0 && err == EIO) ThrowErrno("fsync of directory failed", dir, err);
}

// mkdtemp on "<dir>/.<name>.<tag>-XXXXXX".
fs::path MakeTempDirectory(const fs::path& dir, const std::string& name, const char* tag) {
  std::string tmpl = (dir / fmt::format(".{}.{}-XXXXXX", name, tag)).string();
  std::vector<char> buf(tmpl.begin(), tmpl.end());
  buf.push_back('\0');
  if (::mkdtemp(buf.data()) == nullptr)
    ThrowErrno("cannot create temporary directory", tmpl, errno);
  return fs::path(buf.data());
}

bool IsReplaceableReport(const fs::path& dir) {
  if (fs::is_regular_file(fs::symlink_status(dir / kReportMarker))) return true;
  return fs::is_empty(dir);
}

}  // namespace

void WriteFileAtomically(const fs::path& path, std::string_view contents) {
  const fs::path dir = DirectoryOf(path);
  std::string tmpl = (dir / fmt::format(".{}.tmp-XXXXXX", path.filename().string())).string();
  std::vector<char> buf(tmpl.begin(), tmpl.end());
  buf.push_back('\0');
  const int fd = ::mkstemp(buf.data());
  if (fd < 0) ThrowErrno("cannot create temporary file for", path, errno);
  const fs::path tmp(buf.data());

  auto fail = [&](const char* what, int err) {
    ::close(fd);
    ::unlink(tmp.c_str());
    ThrowErrno(what, path, err);
  };
  const char* p = contents.data();
  std::size_t left = contents.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("write failed", errno);
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  if (::fchmod(fd, kFileMode) != 0) fail("fchmod failed", errno);
  if (::fsync(fd) != 0) fail("fsync failed", errno);
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    ThrowErrno("close failed", path, err);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    ThrowErrno("rename failed", path, err);
  }
  FsyncDirectory(dir);
}

ReportDirectory::ReportDirectory(fs::path final_dir) {
  final_dir_ = fs::absolute(final_dir).lexically_normal();
  if (final_dir_.filename().empty()) final_dir_ = final_dir_.parent_path();  // "report/"
  if (final_dir_.filename().empty() || final_dir_ == final_dir_.root_path()) {
    throw std::invalid_argument(
        fmt::format("report directory '{}' has no name", final_dir.string()));
  }
  const fs::path parent = final_dir_.parent_path();
  fs::create_directories(parent);
  staging_dir_ = MakeTempDirectory(parent, final_dir_.filename().string(), "staging");
  try {
    fs::permissions(staging_dir_, kDirPerms);
    WriteFileAtomically(staging_dir_ / kReportMarker, kMarkerText);
  } catch (...) {
    std::error_code ec;
    fs::remove_all(staging_dir_, ec);
    throw;
  }
}

ReportDirectory::~ReportDirectory() {
  if (!committed_) {
    std::error_code ec;  // a destructor must not throw; a leftover staging dir is harmless
    fs::remove_all(staging_dir_, ec);
  }
}

void ReportDirectory::Write(const fs::path& relative, std::string_view contents) {
  if (committed_) throw std::logic_error("ReportDirectory::Write after Commit");
  if (relative.empty() || !relative.is_relative() || relative.has_root_name() ||
      relative.filename().empty()) {
    throw std::invalid_argument(
        fmt::format("report file '{}': not a relative file path", relative.string()));
  }
  for (const auto& part : relative) {
    if (part == "..") {
      throw std::invalid_argument(
          fmt::format("report file '{}': '..' is not allowed", relative.string()));
    }
  }
  const fs::path target = staging_dir_ / relative;
  fs::create_directories(target.parent_path());
  WriteFileAtomically(target, contents);
}

void ReportDirectory::Commit() {
  if (committed_) throw std::logic_error("ReportDirectory::Commit called twice");
  const fs::path parent = final_dir_.parent_path();
  const fs::file_status status = fs::symlink_status(final_dir_);

  if (!fs::exists(status)) {
    if (::rename(staging_dir_.c_str(), final_dir_.c_str()) != 0) {
      ThrowErrno("cannot move report into place", final_dir_, errno);
    }
  } else {
    if (!fs::is_directory(status)) {
      throw std::runtime_error(fmt::format(
          "refusing to replace '{}': it exists and is not a directory", final_dir_.string()));
    }
    if (!IsReplaceableReport(final_dir_)) {
      throw std::runtime_error(
          fmt::format("refusing to replace '{}': it is neither empty nor a lincov report "
                      "(no {} file)",
                      final_dir_.string(), kReportMarker));
    }
    if (::renameat2(AT_FDCWD, staging_dir_.c_str(), AT_FDCWD, final_dir_.c_str(),
                    RENAME_EXCHANGE) == 0) {
      // staging_dir_ now holds the previous report.
      std::error_code ec;
      fs::remove_all(staging_dir_, ec);
    } else {
      const int err = errno;
      if (err != EINVAL && err != ENOSYS && err != ENOTSUP) {
        ThrowErrno("cannot exchange report directories", final_dir_, err);
      }
      // No RENAME_EXCHANGE here: move the old report aside (onto an empty temporary
      // directory, which rename(2) may replace), then the new one into place.
      const fs::path aside = MakeTempDirectory(parent, final_dir_.filename().string(), "old");
      if (::rename(final_dir_.c_str(), aside.c_str()) != 0) {
        const int e = errno;
        std::error_code ec;
        fs::remove(aside, ec);
        ThrowErrno("cannot move previous report aside", final_dir_, e);
      }
      if (::rename(staging_dir_.c_str(), final_dir_.c_str()) != 0) {
        const int e = errno;
        ::rename(aside.c_str(), final_dir_.c_str());  // put the old report back
        ThrowErrno("cannot move report into place", final_dir_, e);
      }
      std::error_code ec;
      fs::remove_all(aside, ec);
    }
  }
  committed_ = true;
  FsyncDirectory(parent);
}

void WriteReportDirectory(const fs::path& final_dir,
                          const std::function<void(ReportDirectory&)>& fill) {
  ReportDirectory dir(final_dir);
  fill(dir);
  dir.Commit();
}

}  // namespace lincov::reports
