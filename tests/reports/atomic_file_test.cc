// Tests of reports/atomic_file: the oracle is the file system itself, read back with plain
// std::ifstream / directory iteration (no code shared with the writer). No tolerances: file
// contents are compared byte for byte.
#include "reports/atomic_file.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <stdexcept>
#include <string>

namespace lincov::reports {
namespace {
namespace fs = std::filesystem;

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void PlainWrite(const fs::path& p, const std::string& s) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << s;
}

std::set<std::string> Names(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

// Each test works in its own fresh directory under the system temp dir.
class AtomicFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    root_ = fs::temp_directory_path() /
            ("lincov_atomic_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }
  fs::path root_;
};

TEST_F(AtomicFileTest, WritesAndReplacesFileLeavingNoTemporaries) {
  const fs::path file = root_ / "tables.md";
  WriteFileAtomically(file, "first\n");
  EXPECT_EQ(Slurp(file), "first\n");
  const std::string binary("a\0b\n", 4);  // embedded NUL: the writer must not stop at it
  WriteFileAtomically(file, binary);
  EXPECT_EQ(Slurp(file), binary);
  EXPECT_EQ(Names(root_), std::set<std::string>{"tables.md"});
  struct stat st {};
  ASSERT_EQ(::stat(file.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0644u);
}

TEST_F(AtomicFileTest, FailureKeepsOldFileAndNamesThePath) {
  const fs::path file = root_ / "missing_dir" / "x.txt";
  try {
    WriteFileAtomically(file, "data");
    FAIL() << "expected filesystem_error";
  } catch (const fs::filesystem_error& e) {
    EXPECT_NE(std::string(e.what()).find("x.txt"), std::string::npos) << e.what();
  }
  // Target is a directory: rename must fail and the directory stays as it was.
  fs::create_directories(root_ / "adir");
  PlainWrite(root_ / "adir" / "keep", "keep");
  EXPECT_THROW(WriteFileAtomically(root_ / "adir", "data"), fs::filesystem_error);
  EXPECT_EQ(Slurp(root_ / "adir" / "keep"), "keep");
  EXPECT_EQ(Names(root_), std::set<std::string>{"adir"});  // no temporary left behind
}

TEST_F(AtomicFileTest, ReportDirectoryCreatesNewReport) {
  const fs::path report = root_ / "report";
  WriteReportDirectory(report, [](ReportDirectory& dir) {
    dir.Write("tables.md", "md");
    dir.Write("figures/fig1.svg", "<svg/>");
  });
  EXPECT_EQ(Slurp(report / "tables.md"), "md");
  EXPECT_EQ(Slurp(report / "figures" / "fig1.svg"), "<svg/>");
  EXPECT_TRUE(fs::is_regular_file(report / kReportMarker));
  EXPECT_EQ(Names(root_), std::set<std::string>{"report"});  // staging dir is gone
}

TEST_F(AtomicFileTest, CommitReplacesPreviousReportAsAWhole) {
  const fs::path report = root_ / "report";
  WriteReportDirectory(report, [](ReportDirectory& dir) {
    dir.Write("old_only.txt", "old");
    dir.Write("tables.md", "old md");
  });
  WriteReportDirectory(report.string() + "/", [](ReportDirectory& dir) {  // trailing '/'
    dir.Write("tables.md", "new md");
  });
  EXPECT_EQ(Slurp(report / "tables.md"), "new md");
  EXPECT_FALSE(fs::exists(report / "old_only.txt"));  // replaced, not merged
  EXPECT_EQ(Names(root_), std::set<std::string>{"report"});
}

TEST_F(AtomicFileTest, ExceptionInWriterLeavesOldReportUntouched) {
  const fs::path report = root_ / "report";
  WriteReportDirectory(report, [](ReportDirectory& dir) {
    dir.Write("tables.md", "old md");
    dir.Write("figures/a.svg", "old svg");
  });
  EXPECT_THROW(WriteReportDirectory(report,
                                    [](ReportDirectory& dir) {
                                      dir.Write("tables.md", "new md");
                                      dir.Write("figures/a.svg", "new svg");
                                      throw std::runtime_error("gnuplot failed");
                                    }),
               std::runtime_error);
  EXPECT_EQ(Slurp(report / "tables.md"), "old md");
  EXPECT_EQ(Slurp(report / "figures" / "a.svg"), "old svg");
  EXPECT_EQ(Names(report),
            (std::set<std::string>{std::string(kReportMarker), "figures", "tables.md"}));
  EXPECT_EQ(Names(root_), std::set<std::string>{"report"});  // staging removed
}

TEST_F(AtomicFileTest, ExceptionWithoutPreviousReportLeavesNothing) {
  EXPECT_THROW(WriteReportDirectory(root_ / "report",
                                    [](ReportDirectory& dir) {
                                      dir.Write("tables.md", "half");
                                      throw std::runtime_error("failed");
                                    }),
               std::runtime_error);
  EXPECT_TRUE(Names(root_).empty());
}

TEST_F(AtomicFileTest, RefusesToReplaceADirectoryThatIsNotAReport) {
  const fs::path precious = root_ / "home";
  PlainWrite(precious / "thesis.tex", "years of work");
  {
    ReportDirectory dir(precious);
    dir.Write("tables.md", "md");
    EXPECT_THROW(dir.Commit(), std::runtime_error);
  }
  EXPECT_EQ(Names(precious), std::set<std::string>{"thesis.tex"});
  EXPECT_EQ(Slurp(precious / "thesis.tex"), "years of work");
  EXPECT_EQ(Names(root_), std::set<std::string>{"home"});

  // A regular file in the way is refused too; an empty directory is replaced.
  PlainWrite(root_ / "file", "f");
  EXPECT_THROW(WriteReportDirectory(root_ / "file", [](ReportDirectory&) {}), std::runtime_error);
  EXPECT_EQ(Slurp(root_ / "file"), "f");
  fs::create_directories(root_ / "empty");
  WriteReportDirectory(root_ / "empty", [](ReportDirectory& d) { d.Write("a", "b"); });
  EXPECT_EQ(Slurp(root_ / "empty" / "a"), "b");
}

TEST_F(AtomicFileTest, RejectsPathsOutsideTheReport) {
  ReportDirectory dir(root_ / "report");
  EXPECT_THROW(dir.Write("../escape.txt", "x"), std::invalid_argument);
  EXPECT_THROW(dir.Write("/tmp/abs.txt", "x"), std::invalid_argument);
  EXPECT_THROW(dir.Write("", "x"), std::invalid_argument);
  EXPECT_FALSE(fs::exists(root_ / "escape.txt"));
}

}  // namespace
}  // namespace lincov::reports
