#include "reports/html_report.h"

#include <fmt/format.h>

#include <filesystem>
#include <stdexcept>

namespace lincov::reports {
namespace {

constexpr std::string_view kStyle =
    R"(body { font-family: sans-serif; max-width: 70em; margin: 2em auto; padding: 0 1em; color: #222; line-height: 1.4; }
h1 { border-bottom: 2px solid #444; padding-bottom: 0.2em; }
h2 { border-bottom: 1px solid #bbb; padding-bottom: 0.1em; margin-top: 2em; }
nav ul { columns: 2; }
table { border-collapse: collapse; margin: 1em 0; font-variant-numeric: tabular-nums; }
caption { caption-side: top; font-weight: bold; text-align: left; padding-bottom: 0.4em; }
th, td { padding: 0.25em 0.7em; border-bottom: 1px solid #ddd; }
thead th { background: #eef1f5; border-bottom: 1px solid #888; text-align: center; }
tbody th { text-align: left; font-weight: normal; }
td { text-align: right; }
table, thead tr:first-child th { border-top: 2px solid #444; }
tbody tr:last-child th, tbody tr:last-child td { border-bottom: 2px solid #444; }
p.note { font-size: 0.9em; color: #555; margin-top: -0.5em; }
dl { display: grid; grid-template-columns: max-content auto; gap: 0.2em 1.5em; }
dt { font-weight: bold; }
dd { margin: 0; }
figure { margin: 1.5em 0; }
figure img { width: 100%; max-width: 800px; height: auto; border: 1px solid #ddd; }
figcaption { font-size: 0.9em; color: #444; }
)";

constexpr std::string_view kMissingCell = "—";  // U+2014, as in the Markdown writer

void CheckFigurePath(const std::string& path) {
  const std::filesystem::path p(path);
  bool bad = path.empty() || !p.is_relative() || p.has_root_name();
  for (const auto& part : p) bad = bad || part == "..";
  if (bad) {
    throw std::invalid_argument(fmt::format(
        "figure reference '{}': must be a relative path inside the report, without '..'", path));
  }
}

std::string BlockToHtml(const Paragraph& p) { return "<p>" + HtmlEscape(p.text) + "</p>\n"; }

std::string BlockToHtml(const KeyValueList& list) {
  std::string out = "<dl>\n";
  for (const auto& [key, value] : list.items) {
    out += fmt::format("<dt>{}</dt><dd>{}</dd>\n", HtmlEscape(key), HtmlEscape(value));
  }
  return out + "</dl>\n";
}

std::string BlockToHtml(const Table& t) { return TableToHtml(t); }

std::string BlockToHtml(const FigureRef& f) {
  CheckFigurePath(f.path);
  return fmt::format(
      "<figure>\n<img src=\"{}\" alt=\"{}\">\n<figcaption>{}</figcaption>\n</figure>\n",
      HtmlEscape(f.path), HtmlEscape(f.caption), HtmlEscape(f.caption));
}

}  // namespace

FigureRef SvgFigureRef(const std::string& name, std::string caption) {
  return FigureRef{"figures/" + name + ".svg", std::move(caption)};
}

std::string HtmlEscape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string TableToHtml(const Table& table) {
  table.Validate();
  const bool grouped = HasColumnGroups(table);
  std::string out = fmt::format("<table id=\"{}\">\n<caption>{}</caption>\n<thead>\n",
                                HtmlEscape(table.id), HtmlEscape(table.Heading()));
  if (grouped) {
    out +=
        fmt::format("<tr><th rowspan=\"2\" scope=\"col\">{}</th>", HtmlEscape(table.stub_header));
    for (const auto& span : ColumnGroupSpans(table)) {
      if (span.name.empty()) {
        for (std::size_t i = span.first; i < span.first + span.count; ++i) {
          out += fmt::format("<th rowspan=\"2\" scope=\"col\">{}</th>",
                             HtmlEscape(HeaderWithUnit(table.columns[i])));
        }
      } else {
        out += fmt::format("<th colspan=\"{}\" scope=\"colgroup\">{}</th>", span.count,
                           HtmlEscape(span.name));
      }
    }
    out += "</tr>\n<tr>";
    for (const auto& c : table.columns) {
      if (!c.group.empty())
        out += fmt::format("<th scope=\"col\">{}</th>", HtmlEscape(HeaderWithUnit(c)));
    }
    out += "</tr>\n";
  } else {
    out += fmt::format("<tr><th scope=\"col\">{}</th>", HtmlEscape(table.stub_header));
    for (const auto& c : table.columns) {
      out += fmt::format("<th scope=\"col\">{}</th>", HtmlEscape(HeaderWithUnit(c)));
    }
    out += "</tr>\n";
  }
  out += "</thead>\n<tbody>\n";
  for (const auto& row : table.rows) {
    out += fmt::format("<tr><th scope=\"row\">{}</th>", HtmlEscape(row.label));
    for (std::size_t i = 0; i < row.cells.size(); ++i) {
      const bool missing = std::holds_alternative<std::monostate>(row.cells[i]);
      out += "<td>" +
             (missing ? std::string(kMissingCell)
                      : HtmlEscape(FormatCell(row.cells[i], table.columns[i].decimals))) +
             "</td>";
    }
    out += "</tr>\n";
  }
  out += "</tbody>\n</table>\n";
  for (const auto& note : table.notes) out += "<p class=\"note\">" + HtmlEscape(note) + "</p>\n";
  return out;
}

std::string RenderHtml(const HtmlReport& report) {
  std::string out = fmt::format(
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
      "<title>{}</title>\n<style>\n{}</style>\n</head>\n<body>\n<h1>{}</h1>\n",
      HtmlEscape(report.title), kStyle, HtmlEscape(report.title));
  if (report.sections.size() > 1) {
    out += "<nav>\n<ul>\n";
    for (std::size_t i = 0; i < report.sections.size(); ++i) {
      out += fmt::format("<li><a href=\"#section-{}\">{}</a></li>\n", i + 1,
                         HtmlEscape(report.sections[i].heading));
    }
    out += "</ul>\n</nav>\n";
  }
  for (std::size_t i = 0; i < report.sections.size(); ++i) {
    const Section& s = report.sections[i];
    out += fmt::format("<section id=\"section-{}\">\n<h2>{}</h2>\n", i + 1, HtmlEscape(s.heading));
    for (const auto& block : s.blocks) {
      out += std::visit([](const auto& b) { return BlockToHtml(b); }, block);
    }
    out += "</section>\n";
  }
  out += "</body>\n</html>\n";
  return out;
}

}  // namespace lincov::reports
