#pragma once
// A generic, physics-free table model and its writers (Markdown, LaTeX, CSV).
//
// A Table has a stub column (the row labels, e.g. the seed's "Case" 1a ... 3c) and data
// columns. Each data column has a header ("1", "Total"), a unit ("m/s"; empty for none), a
// number of decimals for numeric cells, and an optional group name ("Fixed time of arrival").
// Consecutive columns with the same non-empty group name form one column group, which the
// writers render as a spanning header above the column headers (the layout of the seed's
// Tables II-VII: cases as rows, FTA and FLS column groups).
//
// Numbers are formatted with fmt as "{:.Nf}" (N = the column's decimals), so every writer
// is byte-deterministic; "-0.00" is printed as "0.00". A missing cell (std::monostate) prints
// as an em dash in Markdown ("—"), LaTeX ("---") and HTML, and as an empty field in CSV.
//
// Example:
//   Table t;
//   t.id = "table2";
//   t.number = "II";
//   t.title = "RMS velocity corrections";
//   t.stub_header = "Case";
//   t.columns = {{"1", "m/s", 2, "Fixed time of arrival"}, {"1", "m/s", 2, "Fixed landing site"}};
//   t.AddRow("1a", {1.37, 0.94});
//   std::string md = ToMarkdown(t);
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace lincov::reports {

/// One data column.
struct Column {
  std::string header;   ///< column header text, e.g. "1", "Total"
  std::string unit{};   ///< unit shown in the header as "header (unit)"; empty = no unit
  int decimals{2};      ///< digits after the decimal point for numeric cells, 0..17
  std::string group{};  ///< column-group name; empty = ungrouped
};

/// A cell: missing, text, or a number printed with the column's decimals.
using Cell = std::variant<std::monostate, std::string, double>;

/// One row: the stub (row label, e.g. "1a") and one cell per data column.
struct Row {
  std::string label;
  std::vector<Cell> cells;
};

struct Table {
  std::string id;           ///< [A-Za-z0-9_-]+: LaTeX label "tab:ID", CSV key, HTML id
  std::string number;       ///< optional display number, e.g. "II" (heading "Table II. ...")
  std::string title;        ///< short title, e.g. "RMS velocity corrections"
  std::string stub_header;  ///< header of the row-label column, e.g. "Case"
  std::vector<Column> columns;
  std::vector<Row> rows;
  std::vector<std::string> notes;  ///< paragraphs printed under the table

  /// Appends a row. Throws std::invalid_argument if cells.size() != columns.size().
  void AddRow(std::string label, std::vector<Cell> cells);

  /// "Table II. RMS velocity corrections" if number is set, else the title.
  std::string Heading() const;

  /// Throws std::invalid_argument (naming the table and the offending item) if the id is
  /// empty or has characters outside [A-Za-z0-9_-], a column has decimals outside 0..17, or
  /// a row has the wrong number of cells.
  void Validate() const;
};

/// A maximal run of consecutive data columns with the same group name (possibly empty).
struct ColumnGroupSpan {
  std::string name;   ///< empty for a run of ungrouped columns
  std::size_t first;  ///< index of the first data column of the run
  std::size_t count;  ///< number of columns in the run, >= 1
};

/// The runs of data columns by group, in column order; covers every column exactly once.
std::vector<ColumnGroupSpan> ColumnGroupSpans(const Table& table);

/// True if any data column has a non-empty group.
bool HasColumnGroups(const Table& table);

/// "header (unit)", or "header" if the unit is empty.
std::string HeaderWithUnit(const Column& column);

/// fmt "{:.Nf}" of value; a result that is negative zero ("-0.00") becomes "0.00".
std::string FormatNumber(double value, int decimals);

/// The text of a cell: the string, the formatted number, or "" for a missing cell.
std::string FormatCell(const Cell& cell, int decimals);

/// GitHub pipe table. Layout: "### Heading", a blank line, then the table. With column
/// groups the pipe table's header line holds the group names (in the first column of each
/// group, empty cells for the rest of the group and for ungrouped columns), the delimiter
/// line follows, and the next line holds the column headers with units and the stub header;
/// without groups the header line holds the column headers. Stub left-aligned, data
/// right-aligned. '|' in text is escaped as "\|", newlines become spaces. Each note follows
/// as a paragraph. Ends with a newline.
std::string ToMarkdown(const Table& table);

/// Several tables separated by one blank line.
std::string ToMarkdown(const std::vector<Table>& tables);

/// One LaTeX `table` float with booktabs rules: \caption{title} and \label{tab:ID}; a group
/// header line with \multicolumn over each group and \cmidrule(lr) under it; column headers
/// with units; notes under the tabular in \footnotesize. If `number` is set, \thetable is
/// redefined locally so the caption and references show it. Text is escaped (EscapeLatex).
/// Needs \usepackage{booktabs}.
std::string ToLatex(const Table& table);

/// Several tables, one `table` environment each, separated by a blank line.
std::string ToLatex(const std::vector<Table>& tables);

/// A standalone document (article, utf8 inputenc, booktabs) holding the tables.
std::string ToLatexDocument(const std::vector<Table>& tables);

/// Escapes LaTeX specials (\ { } _ % & # $ ~ ^) and maps a few non-ASCII symbols the
/// reports use (σ ψ φ Δ μ ² ³ ° × ± ≈ — –) to math-mode or ASCII equivalents.
std::string EscapeLatex(std::string_view text);

/// Tidy long-format CSV of many tables in one file: the header line
///   table,row,group,column,unit,value
/// then one line per (table, row, data column) in table, row, column order: the table id,
/// the row label, the column's group (empty if ungrouped), header and unit, and the cell
/// text formatted as in the other writers (numbers with the column's decimals; a missing
/// cell is an empty field). Fields are quoted per RFC 4180 when they contain , " CR or LF.
/// Lines end with "\n".
std::string ToCsv(const std::vector<Table>& tables);

/// One CSV field, quoted per RFC 4180 if needed.
std::string CsvField(std::string_view text);

}  // namespace lincov::reports
