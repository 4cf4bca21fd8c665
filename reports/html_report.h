#pragma once
// One self-contained index.html: inline CSS, no scripts, no external resources, readable
// offline. Sections hold paragraphs, key-value lists (the scenario summary), tables (HTML
// tables with a group header row) and figures.
//
// Figures are referenced, not inlined: <img src="figures/NAME.svg">, a path relative to
// index.html inside the report directory. Inlining several gnuplot SVGs into one page would
// collide their element ids (every gnuplot SVG defines id="gnuplot_canvas", "gpPt0", ... and
// refers to them with <use xlink:href="#gpPt0">), and the report directory keeps the SVG
// files anyway.
//
// All text is HTML-escaped (& < > " '). Output is deterministic (no dates).
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "reports/table.h"

namespace lincov::reports {

struct Paragraph {
  std::string text;
};

/// A definition list, e.g. {"Injection epoch", "1966-01-01 00:00 TDB"}.
struct KeyValueList {
  std::vector<std::pair<std::string, std::string>> items;
};

/// A figure file shown with <img>. `path` is relative to index.html, without ".." (e.g.
/// "figures/fig1.svg"); `caption` is also the alt text.
struct FigureRef {
  std::string path;
  std::string caption;
};

/// The reference to figures/NAME.svg.
FigureRef SvgFigureRef(const std::string& name, std::string caption);

using Block = std::variant<Paragraph, KeyValueList, Table, FigureRef>;

struct Section {
  std::string heading;
  std::vector<Block> blocks;
};

struct HtmlReport {
  std::string title;
  std::vector<Section> sections;
};

/// & < > " ' escaped as entities.
std::string HtmlEscape(std::string_view text);

/// <table> with a caption (the table's heading), a group header row (colspan per group,
/// rowspan=2 for the stub and ungrouped columns) and a header row with units; row labels as
/// <th scope="row">; a missing cell as "—"; notes as <p class="note"> after the table.
std::string TableToHtml(const Table& table);

/// The whole page. Throws std::invalid_argument for a FigureRef path that is empty, absolute
/// or contains "..", or a table that fails Table::Validate().
std::string RenderHtml(const HtmlReport& report);

}  // namespace lincov::reports
