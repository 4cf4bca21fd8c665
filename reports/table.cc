#include "reports/table.h"

#include <fmt/format.h>

#include <array>
#include <stdexcept>
#include <utility>

namespace lincov::reports {
namespace {

constexpr int kMaxDecimals = 17;               // beyond this a double has no more digits
constexpr std::string_view kEmDashUtf8 = "—";  // U+2014, missing cell in Markdown
constexpr std::string_view kEmDashLatex = "---";

bool IsIdChar(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
         c == '-';
}

std::string EscapeMarkdown(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    if (c == '|') {
      out += "\\|";
    } else if (c == '\n' || c == '\r') {
      out += ' ';
    } else {
      out += c;
    }
  }
  return out;
}

std::string MarkdownLine(const std::vector<std::string>& cells) {
  std::string line = "|";
  for (const auto& c : cells) {
    line += c.empty() ? std::string(" |") : " " + c + " |";
  }
  line += "\n";
  return line;
}

std::string MarkdownCell(const Cell& cell, int decimals) {
  if (std::holds_alternative<std::monostate>(cell)) return std::string(kEmDashUtf8);
  return EscapeMarkdown(FormatCell(cell, decimals));
}

std::string LatexCell(const Cell& cell, int decimals) {
  if (std::holds_alternative<std::monostate>(cell)) return std::string(kEmDashLatex);
  return EscapeLatex(FormatCell(cell, decimals));
}

}  // namespace

void Table::AddRow(std::string label, std::vector<Cell> cells) {
  if (cells.size() != columns.size()) {
    throw std::invalid_argument(fmt::format("table '{}': row '{}' has {} cells, expected {}", id,
                                            label, cells.size(), columns.size()));
  }
  rows.push_back(Row{std::move(label), std::move(cells)});
}

std::string Table::Heading() const {
  return number.empty() ? title : fmt::format("Table {}. {}", number, title);
}

void Table::Validate() const {
  if (id.empty()) throw std::invalid_argument(fmt::format("table '{}': empty id", title));
  for (char c : id) {
    if (!IsIdChar(c)) {
      throw std::invalid_argument(
          fmt::format("table id '{}': character '{}' is not in [A-Za-z0-9_-]", id, c));
    }
  }
  for (const auto& col : columns) {
    if (col.decimals < 0 || col.decimals > kMaxDecimals) {
      throw std::invalid_argument(
          fmt::format("table '{}': column '{}' has decimals {}, not in 0..{}", id, col.header,
                      col.decimals, kMaxDecimals));
    }
  }
  for (const auto& row : rows) {
    if (row.cells.size() != columns.size()) {
      throw std::invalid_argument(fmt::format("table '{}': row '{}' has {} cells, expected {}", id,
                                              row.label, row.cells.size(), columns.size()));
    }
  }
}

std::vector<ColumnGroupSpan> ColumnGroupSpans(const Table& table) {
  std::vector<ColumnGroupSpan> spans;
  for (std::size_t i = 0; i < table.columns.size(); ++i) {
    const std::string& g = table.columns[i].group;
    if (!spans.empty() && spans.back().name == g) {
      ++spans.back().count;
    } else {
      spans.push_back(ColumnGroupSpan{g, i, 1});
    }
  }
  return spans;
}

bool HasColumnGroups(const Table& table) {
  for (const auto& c : table.columns) {
    if (!c.group.empty()) return true;
  }
  return false;
}

std::string HeaderWithUnit(const Column& column) {
  return column.unit.empty() ? column.header : fmt::format("{} ({})", column.header, column.unit);
}

std::string FormatNumber(double value, int decimals) {
  std::string s = fmt::format("{:.{}f}", value, decimals);
  if (s.size() > 1 && s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) {
    s.erase(0, 1);  // "-0.00" -> "0.00"
  }
  return s;
}

std::string FormatCell(const Cell& cell, int decimals) {
  if (const auto* s = std::get_if<std::string>(&cell)) return *s;
  if (const auto* d = std::get_if<double>(&cell)) return FormatNumber(*d, decimals);
  return {};
}

std::string ToMarkdown(const Table& table) {
  table.Validate();
  std::string out = fmt::format("### {}\n\n", EscapeMarkdown(table.Heading()));

  std::vector<std::string> headers{EscapeMarkdown(table.stub_header)};
  for (const auto& c : table.columns) headers.push_back(EscapeMarkdown(HeaderWithUnit(c)));

  std::string delimiter = "| :--- |";
  for (std::size_t i = 0; i < table.columns.size(); ++i) delimiter += " ---: |";
  delimiter += "\n";

  if (HasColumnGroups(table)) {
    std::vector<std::string> group_line(table.columns.size() + 1);
    for (const auto& span : ColumnGroupSpans(table)) {
      group_line[span.first + 1] = EscapeMarkdown(span.name);
    }
    out += MarkdownLine(group_line);
    out += delimiter;
    out += MarkdownLine(headers);
  } else {
    out += MarkdownLine(headers);
    out += delimiter;
  }
  for (const auto& row : table.rows) {
    std::vector<std::string> cells{EscapeMarkdown(row.label)};
    for (std::size_t i = 0; i < row.cells.size(); ++i) {
      cells.push_back(MarkdownCell(row.cells[i], table.columns[i].decimals));
    }
    out += MarkdownLine(cells);
  }
  for (const auto& note : table.notes) out += "\n" + EscapeMarkdown(note) + "\n";
  return out;
}

std::string ToMarkdown(const std::vector<Table>& tables) {
  std::string out;
  for (std::size_t i = 0; i < tables.size(); ++i) {
    if (i > 0) out += "\n";
    out += ToMarkdown(tables[i]);
  }
  return out;
}

std::string EscapeLatex(std::string_view text) {
  // Multi-byte UTF-8 symbols first (longest match is unique: all entries are whole code points).
  static constexpr std::array<std::pair<std::string_view, std::string_view>, 13> kSymbols{{
      {"σ", "$\\sigma$"},
      {"ψ", "$\\psi$"},
      {"φ", "$\\phi$"},
      {"Δ", "$\\Delta$"},
      {"μ", "$\\mu$"},
      {"²", "$^{2}$"},
      {"³", "$^{3}$"},
      {"°", "$^{\\circ}$"},
      {"×", "$\\times$"},
      {"±", "$\\pm$"},
      {"≈", "$\\approx$"},
      {"—", "---"},
      {"–", "--"},
  }};
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size();) {
    bool matched = false;
    for (const auto& [utf8, latex] : kSymbols) {
      if (text.substr(i, utf8.size()) == utf8) {
        out += latex;
        i += utf8.size();
        matched = true;
        break;
      }
    }
    if (matched) continue;
    const char c = text[i++];
    switch (c) {
      case '\\':
        out += "\\textbackslash{}";
        break;
      case '{':
        out += "\\{";
        break;
      case '}':
        out += "\\}";
        break;
      case '_':
        out += "\\_";
        break;
      case '%':
        out += "\\%";
        break;
      case '&':
        out += "\\&";
        break;
      case '#':
        out += "\\#";
        break;
      case '$':
        out += "\\$";
        break;
      case '~':
        out += "\\textasciitilde{}";
        break;
      case '^':
        out += "\\textasciicircum{}";
        break;
      case '\n':
      case '\r':
        out += ' ';
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string ToLatex(const Table& table) {
  table.Validate();
  const std::size_t n = table.columns.size() + 1;  // stub + data columns
  std::string out = "\\begin{table}[htbp]\n\\centering\n";
  if (!table.number.empty()) {
    out += fmt::format("\\renewcommand{{\\thetable}}{{{}}}\n", EscapeLatex(table.number));
  }
  out += fmt::format("\\caption{{{}}}\n\\label{{tab:{}}}\n", EscapeLatex(table.title), table.id);
  out += "\\begin{tabular}{l" + std::string(n - 1, 'r') + "}\n\\toprule\n";

  if (HasColumnGroups(table)) {
    std::string groups;
    std::string rules;
    for (const auto& span : ColumnGroupSpans(table)) {
      if (span.name.empty()) {
        for (std::size_t k = 0; k < span.count; ++k) groups += " &";
        continue;
      }
      const std::size_t first = span.first + 2;  // 1-based, after the stub column
      groups +=
          fmt::format(" & \\multicolumn{{{}}}{{c}}{{{}}}", span.count, EscapeLatex(span.name));
      rules += fmt::format(" \\cmidrule(lr){{{}-{}}}", first, first + span.count - 1);
    }
    out += groups.substr(1) + " \\\\\n" + rules.substr(1) + "\n";
  }
  out += EscapeLatex(table.stub_header);
  for (const auto& c : table.columns) out += " & " + EscapeLatex(HeaderWithUnit(c));
  out += " \\\\\n\\midrule\n";
  for (const auto& row : table.rows) {
    out += EscapeLatex(row.label);
    for (std::size_t i = 0; i < row.cells.size(); ++i) {
      out += " & " + LatexCell(row.cells[i], table.columns[i].decimals);
    }
    out += " \\\\\n";
  }
  out += "\\bottomrule\n\\end{tabular}\n";
  for (const auto& note : table.notes) {
    out += "\n\\smallskip\n{\\footnotesize " + EscapeLatex(note) + "\\par}\n";
  }
  out += "\\end{table}\n";
  return out;
}

std::string ToLatex(const std::vector<Table>& tables) {
  std::string out;
  for (std::size_t i = 0; i < tables.size(); ++i) {
    if (i > 0) out += "\n";
    out += ToLatex(tables[i]);
  }
  return out;
}

std::string ToLatexDocument(const std::vector<Table>& tables) {
  return "\\documentclass{article}\n\\usepackage[utf8]{inputenc}\n\\usepackage{booktabs}\n"
         "\\begin{document}\n\n" +
         ToLatex(tables) + "\n\\end{document}\n";
}

std::string CsvField(std::string_view text) {
  if (text.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(text);
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

std::string ToCsv(const std::vector<Table>& tables) {
  std::string out = "table,row,group,column,unit,value\n";
  for (const auto& table : tables) {
    table.Validate();
    for (const auto& row : table.rows) {
      for (std::size_t i = 0; i < row.cells.size(); ++i) {
        const Column& c = table.columns[i];
        out += fmt::format("{},{},{},{},{},{}\n", CsvField(table.id), CsvField(row.label),
                           CsvField(c.group), CsvField(c.header), CsvField(c.unit),
                           CsvField(FormatCell(row.cells[i], c.decimals)));
      }
    }
  }
  return out;
}

}  // namespace lincov::reports
