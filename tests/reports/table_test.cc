// Tests of reports/table: the writers against hand-written expected text (the oracle is the
// layout described in table.h, typed out by hand; no code is shared). All comparisons are
// exact string equality: the writers promise byte-deterministic output, so there is no
// tolerance to choose.
#include "reports/table.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace lincov::reports {
namespace {

// A two-group table in the seed's Table II layout (cases as rows, FTA and FLS groups), with
// an ungrouped column, a missing cell and a value that rounds to negative zero.
Table TwoGroupTable() {
  Table t;
  t.id = "rms_dv";
  t.number = "II";
  t.title = "RMS velocity corrections";
  t.stub_header = "Case";
  t.columns = {
      {"kσ", "", 0, ""},
      {"1", "m/s", 2, "Fixed time of arrival"},
      {"Total", "m/s", 2, "Fixed time of arrival"},
      {"1", "m/s", 2, "Fixed landing site"},
      {"Total", "m/s", 2, "Fixed landing site"},
  };
  t.AddRow("1a", {1.0, 1.37, 3.17, 0.94, 1.63});
  t.AddRow("3c", {100.0, 28.62, 32.08, std::monostate{}, -0.001});
  t.notes = {"Values in m/s."};
  return t;
}

TEST(TableTest, MarkdownOfTwoGroupTable) {
  const std::string expected =
      "### Table II. RMS velocity corrections\n"
      "\n"
      "| | | Fixed time of arrival | | Fixed landing site | |\n"
      "| :--- | ---: | ---: | ---: | ---: | ---: |\n"
      "| Case | kσ | 1 (m/s) | Total (m/s) | 1 (m/s) | Total (m/s) |\n"
      "| 1a | 1 | 1.37 | 3.17 | 0.94 | 1.63 |\n"
      "| 3c | 100 | 28.62 | 32.08 | — | 0.00 |\n"
      "\n"
      "Values in m/s.\n";
  EXPECT_EQ(ToMarkdown(TwoGroupTable()), expected);
}

TEST(TableTest, MarkdownWithoutGroupsHasOneHeaderLine) {
  Table t;
  t.id = "t4";
  t.title = "RMS perigee altitude deviations";
  t.stub_header = "Case";
  t.columns = {{"FTA", "km", 2, ""}, {"FLS", "km", 1, ""}};
  t.AddRow("1a", {1.454, 1.44});
  const std::string expected =
      "### RMS perigee altitude deviations\n"
      "\n"
      "| Case | FTA (km) | FLS (km) |\n"
      "| :--- | ---: | ---: |\n"
      "| 1a | 1.45 | 1.4 |\n";
  EXPECT_EQ(ToMarkdown(t), expected);
}

TEST(TableTest, LatexOfTwoGroupTable) {
  const std::string expected =
      "\\begin{table}[htbp]\n"
      "\\centering\n"
      "\\renewcommand{\\thetable}{II}\n"
      "\\caption{RMS velocity corrections}\n"
      "\\label{tab:rms_dv}\n"
      "\\begin{tabular}{lrrrrr}\n"
      "\\toprule\n"
      "& & \\multicolumn{2}{c}{Fixed time of arrival} & \\multicolumn{2}{c}{Fixed landing site} "
      "\\\\\n"
      "\\cmidrule(lr){3-4} \\cmidrule(lr){5-6}\n"
      "Case & k$\\sigma$ & 1 (m/s) & Total (m/s) & 1 (m/s) & Total (m/s) \\\\\n"
      "\\midrule\n"
      "1a & 1 & 1.37 & 3.17 & 0.94 & 1.63 \\\\\n"
      "3c & 100 & 28.62 & 32.08 & --- & 0.00 \\\\\n"
      "\\bottomrule\n"
      "\\end{tabular}\n"
      "\n"
      "\\smallskip\n"
      "{\\footnotesize Values in m/s.\\par}\n"
      "\\end{table}\n";
  EXPECT_EQ(ToLatex(TwoGroupTable()), expected);
}

TEST(TableTest, CsvIsTidyLongFormat) {
  Table second;
  second.id = "t7";
  second.title = "Landing time";
  second.stub_header = "Case";
  second.columns = {{"Total", "s", 0, "Fixed landing site"}};
  second.AddRow("1b", {69.6});
  const std::string expected =
      "table,row,group,column,unit,value\n"
      "rms_dv,1a,,kσ,,1\n"
      "rms_dv,1a,Fixed time of arrival,1,m/s,1.37\n"
      "rms_dv,1a,Fixed time of arrival,Total,m/s,3.17\n"
      "rms_dv,1a,Fixed landing site,1,m/s,0.94\n"
      "rms_dv,1a,Fixed landing site,Total,m/s,1.63\n"
      "rms_dv,3c,,kσ,,100\n"
      "rms_dv,3c,Fixed time of arrival,1,m/s,28.62\n"
      "rms_dv,3c,Fixed time of arrival,Total,m/s,32.08\n"
      "rms_dv,3c,Fixed landing site,1,m/s,\n"
      "rms_dv,3c,Fixed landing site,Total,m/s,0.00\n"
      "t7,1b,Fixed landing site,Total,s,70\n";
  EXPECT_EQ(ToCsv({TwoGroupTable(), second}), expected);
}

TEST(TableTest, EscapesLatexSpecials) {
  EXPECT_EQ(EscapeLatex("a_b 5% R&D #1"), "a\\_b 5\\% R\\&D \\#1");
  EXPECT_EQ(EscapeLatex("$x$ {y} ~ ^ \\"),
            "\\$x\\$ \\{y\\} \\textasciitilde{} \\textasciicircum{} \\textbackslash{}");
  EXPECT_EQ(EscapeLatex("km² ±1° — 3×σ"), "km$^{2}$ $\\pm$1$^{\\circ}$ --- 3$\\times$$\\sigma$");
}

TEST(TableTest, EscapesInTableText) {
  Table t;
  t.id = "esc";
  t.title = "x_1 & 50%";
  t.stub_header = "a|b";
  t.columns = {{"c#1", "m/s", 1, ""}};
  t.AddRow("r|1", {std::string("p|q")});
  const std::string md = ToMarkdown(t);
  EXPECT_NE(md.find("| a\\|b | c#1 (m/s) |"), std::string::npos) << md;
  EXPECT_NE(md.find("| r\\|1 | p\\|q |"), std::string::npos) << md;
  const std::string tex = ToLatex(t);
  EXPECT_NE(tex.find("\\caption{x\\_1 \\& 50\\%}"), std::string::npos) << tex;
  EXPECT_NE(tex.find("a|b & c\\#1 (m/s) \\\\"), std::string::npos) << tex;
}

TEST(TableTest, CsvQuotesFieldsPerRfc4180) {
  EXPECT_EQ(CsvField("plain"), "plain");
  EXPECT_EQ(CsvField("say \"hi\", ok"), "\"say \"\"hi\"\", ok\"");
  EXPECT_EQ(CsvField("two\nlines"), "\"two\nlines\"");
}

TEST(TableTest, FormatsNumbersWithFixedDecimals) {
  EXPECT_EQ(FormatNumber(3.14159, 2), "3.14");
  EXPECT_EQ(FormatNumber(2.5e-7, 3), "0.000");
  EXPECT_EQ(FormatNumber(-2.5e-7, 3), "0.000");  // negative zero is not printed
  EXPECT_EQ(FormatNumber(-1.006, 2), "-1.01");
  EXPECT_EQ(FormatNumber(227.8, 0), "228");
}

TEST(TableTest, RendersAreByteIdentical) {
  const Table a = TwoGroupTable();
  const Table b = TwoGroupTable();
  EXPECT_EQ(ToMarkdown(a), ToMarkdown(b));
  EXPECT_EQ(ToLatex(a), ToLatex(b));
  EXPECT_EQ(ToCsv({a}), ToCsv({b}));
}

TEST(TableTest, GroupSpansCoverColumnsInOrder) {
  const auto spans = ColumnGroupSpans(TwoGroupTable());
  ASSERT_EQ(spans.size(), 3u);
  EXPECT_EQ(spans[0].name, "");
  EXPECT_EQ(spans[0].first, 0u);
  EXPECT_EQ(spans[0].count, 1u);
  EXPECT_EQ(spans[1].name, "Fixed time of arrival");
  EXPECT_EQ(spans[1].first, 1u);
  EXPECT_EQ(spans[1].count, 2u);
  EXPECT_EQ(spans[2].name, "Fixed landing site");
  EXPECT_EQ(spans[2].first, 3u);
  EXPECT_EQ(spans[2].count, 2u);
}

TEST(TableTest, RejectsBadInput) {
  Table t = TwoGroupTable();
  EXPECT_THROW(t.AddRow("short", {1.0}), std::invalid_argument);
  t.id = "has space";
  EXPECT_THROW(ToMarkdown(t), std::invalid_argument);
  t.id = "ok";
  t.columns[1].decimals = 18;
  EXPECT_THROW(ToCsv({t}), std::invalid_argument);
  t.columns[1].decimals = 2;
  t.rows[0].cells.pop_back();  // bypassing AddRow
  EXPECT_THROW(ToLatex(t), std::invalid_argument);
}

// The issue asks that tables.tex compile; run pdflatex on a standalone document if present.
TEST(TableTest, LatexDocumentCompilesWithPdflatex) {
  if (std::system("command -v pdflatex >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "pdflatex is not installed (Debian: texlive-latex-base); not compiled";
  }
  const auto dir =
      std::filesystem::temp_directory_path() / ("lincov_table_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  {
    std::ofstream out(dir / "tables.tex");
    out << ToLatexDocument({TwoGroupTable()});
  }
  const std::string cmd = "cd '" + dir.string() +
                          "' && pdflatex -interaction=nonstopmode -halt-on-error tables.tex "
                          ">/dev/null 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << "see " << (dir / "tables.log");
  if (!HasFailure()) std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace lincov::reports
