// Tests of reports/html_report. Oracles: hand-written expected fragments (a table's <thead>
// typed out by hand) and substring/absence checks on the page. No tolerances: text output.
#include "reports/html_report.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace lincov::reports {
namespace {

std::size_t Count(const std::string& haystack, const std::string& needle) {
  std::size_t n = 0;
  for (std::size_t pos = haystack.find(needle); pos != std::string::npos;
       pos = haystack.find(needle, pos + needle.size())) {
    ++n;
  }
  return n;
}

Table GroupedTable(const std::string& id) {
  Table t;
  t.id = id;
  t.number = "IV";
  t.title = "RMS perigee altitude deviations";
  t.stub_header = "Case";
  t.columns = {{"kσ", "", 0, ""},
               {"Total", "km", 2, "Fixed time of arrival"},
               {"Total", "km", 2, "Fixed landing site"}};
  t.AddRow("1a", {1.0, 1.45, 1.44});
  t.AddRow("3c", {100.0, std::monostate{}, 2.2});
  t.notes = {"Perigee <altitude> & more"};
  return t;
}

HtmlReport SampleReport() {
  HtmlReport r;
  r.title = "Lunar return <McLean & Cicolani>";
  Section scenario{"Scenario", {}};
  scenario.blocks.push_back(Paragraph{"Injection at t < 0 is \"nominal\""});
  scenario.blocks.push_back(KeyValueList{{{"Entry radius", "6500 km"}, {"a<b", "c&d"}}});
  Section results{"Results", {}};
  results.blocks.push_back(GroupedTable("table4"));
  results.blocks.push_back(GroupedTable("table5"));
  results.blocks.push_back(SvgFigureRef("fig1", "Figure 1 <ratio>"));
  results.blocks.push_back(FigureRef{"figures/rms_position.svg", "RMS position"});
  r.sections = {scenario, results};
  return r;
}

TEST(HtmlReportTest, TableHasGroupHeaderRow) {
  const std::string html = TableToHtml(GroupedTable("table4"));
  const std::string expected_head =
      "<table id=\"table4\">\n"
      "<caption>Table IV. RMS perigee altitude deviations</caption>\n"
      "<thead>\n"
      "<tr><th rowspan=\"2\" scope=\"col\">Case</th><th rowspan=\"2\" scope=\"col\">kσ</th>"
      "<th colspan=\"1\" scope=\"colgroup\">Fixed time of arrival</th>"
      "<th colspan=\"1\" scope=\"colgroup\">Fixed landing site</th></tr>\n"
      "<tr><th scope=\"col\">Total (km)</th><th scope=\"col\">Total (km)</th></tr>\n"
      "</thead>\n";
  EXPECT_EQ(html.substr(0, expected_head.size()), expected_head) << html;
  EXPECT_NE(html.find("<tr><th scope=\"row\">3c</th><td>100</td><td>—</td><td>2.20</td></tr>"),
            std::string::npos)
      << html;
  EXPECT_NE(html.find("<p class=\"note\">Perigee &lt;altitude&gt; &amp; more</p>"),
            std::string::npos)
      << html;
}

TEST(HtmlReportTest, PageHasEveryTableAndFigure) {
  const std::string html = RenderHtml(SampleReport());
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(html.find("<meta charset=\"utf-8\">"), std::string::npos);
  EXPECT_NE(html.find("<table id=\"table4\">"), std::string::npos);
  EXPECT_NE(html.find("<table id=\"table5\">"), std::string::npos);
  EXPECT_EQ(Count(html, "<table "), 2u);
  EXPECT_NE(html.find("<img src=\"figures/fig1.svg\" alt=\"Figure 1 &lt;ratio&gt;\">"),
            std::string::npos);
  EXPECT_NE(html.find("<img src=\"figures/rms_position.svg\""), std::string::npos);
  EXPECT_EQ(Count(html, "<img "), 2u);
  EXPECT_NE(html.find("<a href=\"#section-2\">Results</a>"), std::string::npos);
  EXPECT_NE(html.find("<dt>a&lt;b</dt><dd>c&amp;d</dd>"), std::string::npos);
}

TEST(HtmlReportTest, EscapesAllText) {
  const std::string html = RenderHtml(SampleReport());
  EXPECT_NE(html.find("<title>Lunar return &lt;McLean &amp; Cicolani&gt;</title>"),
            std::string::npos);
  EXPECT_NE(html.find("<p>Injection at t &lt; 0 is &quot;nominal&quot;</p>"), std::string::npos);
  // No unescaped user '<' survived anywhere.
  EXPECT_EQ(html.find("<McLean"), std::string::npos);
  EXPECT_EQ(html.find("t < 0"), std::string::npos);
  EXPECT_EQ(html.find("<altitude>"), std::string::npos);
  EXPECT_EQ(html.find("<ratio>"), std::string::npos);
  EXPECT_EQ(HtmlEscape("<a href='x'>&</a>"), "&lt;a href=&#39;x&#39;&gt;&amp;&lt;/a&gt;");
}

TEST(HtmlReportTest, SelfContainedAndDeterministic) {
  const std::string html = RenderHtml(SampleReport());
  EXPECT_EQ(html, RenderHtml(SampleReport()));
  // Readable offline: no scripts, no external style sheets or URLs.
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
  EXPECT_EQ(html.find("@import"), std::string::npos);
  EXPECT_NE(html.find("<style>"), std::string::npos);
}

TEST(HtmlReportTest, RejectsFigurePathsOutsideTheReport) {
  HtmlReport r;
  r.title = "t";
  r.sections = {Section{"s", {FigureRef{"../outside.svg", "x"}}}};
  EXPECT_THROW(RenderHtml(r), std::invalid_argument);
  r.sections = {Section{"s", {FigureRef{"/abs/fig.svg", "x"}}}};
  EXPECT_THROW(RenderHtml(r), std::invalid_argument);
}

}  // namespace
}  // namespace lincov::reports
