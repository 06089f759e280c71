#include "core/record/log_table.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <tuple>

#include <fmt/core.h>

#include "core/record/load_history.h"
#include "core/util/error.h"

namespace tubescope {
namespace {

using Line = LogLine;

std::string Trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

}  // namespace

std::string LowerText(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

namespace {

// `growing`: a last line without its newline is still being written and is left out.
std::vector<Line> ReadLines(const std::filesystem::path& file, bool growing,
                            const std::string& kind) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file, "", "cannot read the " + kind);
  std::vector<Line> lines;
  std::string text;
  for (int n = 1; std::getline(in, text); ++n) {
    if (growing && in.eof()) break;                                      // no newline after it
    if (n == 1 && text.rfind("\xEF\xBB\xBF", 0) == 0) text.erase(0, 3);  // UTF-8 BOM
    if (!text.empty() && text.back() == '\r') text.pop_back();
    lines.push_back({n, text});
  }
  return lines;
}

}  // namespace

// Cells of one line: `delim` separated ("" quotes, "" inside them for one "), or runs of
// blanks for ' '.
std::vector<std::string> SplitLogLine(const std::string& s, char delim) {
  std::vector<std::string> cells;
  std::string cell;
  bool quoted = false, any = false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (quoted) {
      if (c == '"' && i + 1 < s.size() && s[i + 1] == '"') {
        cell += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cell += c;
      }
      continue;
    }
    const bool sep = delim == ' ' ? (c == ' ' || c == '\t') : c == delim;
    if (c == '"') {
      quoted = true;
      any = true;
    } else if (sep) {
      if (delim == ' ' && Trim(cell).empty() && !any) continue;  // runs of blanks
      cells.push_back(Trim(cell));
      cell.clear();
      any = false;
    } else {
      cell += c;
      any = true;
    }
  }
  if (any || !cell.empty() || delim != ' ') cells.push_back(Trim(cell));
  return cells;
}

bool ParseLogNumber(std::string cell, char decimal, double* value) {
  cell = Trim(cell);
  if (cell.empty()) return false;
  if (decimal == ',') std::replace(cell.begin(), cell.end(), ',', '.');
  char* end = nullptr;
  *value = std::strtod(cell.c_str(), &end);
  return end == cell.c_str() + cell.size() && std::isfinite(*value);
}

namespace {

bool AllNumbers(const std::vector<std::string>& cells, char decimal) {
  double v = 0.;
  for (const std::string& c : cells) {
    if (!ParseLogNumber(c, decimal, &v)) return false;
  }
  return !cells.empty();
}

bool Blank(const std::string& s) { return Trim(s).empty(); }

// The number of data lines at the end of the file with `delim` and `decimal` (the same count of
// numeric cells, at least 2), and where they start.
int DataLines(const std::vector<Line>& lines, char delim, char decimal, std::size_t* first) {
  std::size_t i = lines.size(), cols = 0;
  while (i > 0 && Blank(lines[i - 1].text)) --i;
  int n = 0;
  for (; i > 0; --i, ++n) {
    const auto cells = SplitLogLine(lines[i - 1].text, delim);
    if (cells.size() < 2 || (cols && cells.size() != cols) || !AllNumbers(cells, decimal)) break;
    cols = cells.size();
  }
  *first = i;
  return n;
}

// "Load (kN)", "Load [kN]", "Load, kN" -> ("Load", "kN").
std::pair<std::string, std::string> NameAndUnit(const std::string& header) {
  const std::string h = Trim(header);
  for (const auto& [open, close] : {std::pair{'(', ')'}, {'[', ']'}}) {
    const auto a = h.rfind(open);
    if (a != std::string::npos && !h.empty() && h.back() == close && a > 0) {
      return {Trim(h.substr(0, a)), Trim(h.substr(a + 1, h.size() - a - 2))};
    }
  }
  return {h, ""};
}

}  // namespace

std::string CleanUnit(std::string u) {
  u = Trim(u);
  if (u.size() >= 2 &&
      ((u.front() == '(' && u.back() == ')') || (u.front() == '[' && u.back() == ']'))) {
    u = Trim(u.substr(1, u.size() - 2));
  }
  return u;
}

namespace {

bool LooksLikeUnits(const std::vector<std::string>& cells) {
  int known = 0;
  for (const std::string& c : cells) {
    const std::string u = CleanUnit(c);
    if (u.empty()) continue;
    if (UnitFactor("time", u) || UnitFactor("displacement", u) || UnitFactor("load", u) ||
        UnitFactor("strain", u) || c.front() == '(' || c.front() == '[') {
      ++known;
    } else if (u.find(' ') != std::string::npos || u.size() > 12) {
      return false;  // a title or a second header, not a unit
    }
  }
  return known > 0;
}

struct Layout {
  char delim = ',', decimal = '.';
  std::string name = "table";
};

// MTS 793 MultiPurpose TestWare's first line: MTS793|MPT|ENU|1|iDelim|sDecimal|... (iDelim 0
// space, 1 comma, 2 tab; the 793 manual's "Data File Header").
std::optional<Layout> Mts793(const std::vector<Line>& lines, const std::filesystem::path& file) {
  if (lines.empty() || lines[0].text.rfind("MTS793|", 0) != 0) return std::nullopt;
  const auto f = SplitLogLine(lines[0].text, '|');
  if (f.size() < 6 || f[4].size() != 1 || f[4][0] < '0' || f[4][0] > '2' || f[5].size() != 1) {
    throw InputError(file, 1,
                     "an MTS793 header needs its delimiter (0, 1 or 2) and decimal separator "
                     "as fields 5 and 6, got '" +
                         lines[0].text + "'");
  }
  Layout l;
  l.delim = f[4][0] == '0' ? ' ' : f[4][0] == '1' ? ',' : '\t';
  l.decimal = f[5][0];
  l.name = "mts793";
  return l;
}

Layout Detect(const std::vector<Line>& lines, const std::filesystem::path& file,
              const std::string& columns) {
  if (auto l = Mts793(lines, file)) return *l;
  Layout best;
  int most = 0;
  for (const auto& [delim, decimal] : {std::pair{',', '.'},
                                       {'\t', '.'},
                                       {'\t', ','},
                                       {';', '.'},
                                       {';', ','},
                                       {' ', '.'},
                                       {' ', ','}}) {
    std::size_t first = 0;
    const int n = DataLines(lines, delim, decimal, &first);
    if (n > most) most = n, best.delim = delim, best.decimal = decimal;
  }
  if (most == 0) {
    throw InputError(file, "",
                     "no data found: expected rows of numbers (" + columns +
                         ") separated by commas, tabs, semicolons or blanks at the end of the "
                         "file");
  }
  return best;
}

// The log's header above its data: the nearest line above the data with as many cells (a units
// row may sit between it and the data), and that units row.
struct LogHeader {
  std::size_t index = 0;  // of the header line
  std::vector<std::string> cells, units;
};

LogHeader FindHeader(const std::vector<Line>& lines, const Layout& layout, std::size_t data,
                     std::size_t cols, const std::filesystem::path& file) {
  std::size_t h = data;
  while (h > 0 && Blank(lines[h - 1].text)) --h;
  if (h == 0) throw InputError(file, "", "no header line above the data (expected column names)");
  LogHeader out;
  out.cells = SplitLogLine(lines[h - 1].text, layout.delim);
  out.index = h - 1;
  if (out.cells.size() != cols) {
    throw InputError(file, lines[out.index].number,
                     fmt::format("expected a header of {} column names above the data, got {} "
                                 "cells",
                                 cols, out.cells.size()));
  }
  if (LooksLikeUnits(out.cells) && out.index > 0) {
    std::size_t above = out.index;
    while (above > 0 && Blank(lines[above - 1].text)) --above;
    if (above > 0 && SplitLogLine(lines[above - 1].text, layout.delim).size() == cols) {
      out.units = out.cells;
      out.index = above - 1;
      out.cells = SplitLogLine(lines[out.index].text, layout.delim);
    }
  }
  return out;
}

}  // namespace

std::size_t PickLogColumn(const std::vector<std::string>& names, const std::string& spec,
                          const std::vector<std::string>& keywords, const std::string& role,
                          const std::string& option, bool required,
                          const std::filesystem::path& file, int header_line) {
  const std::string listed = [&] {
    std::string s;
    for (std::size_t i = 0; i < names.size(); ++i)
      s += fmt::format("{}{}='{}'", i ? ", " : "", i + 1, names[i]);
    return s;
  }();
  if (!spec.empty()) {
    if (std::all_of(spec.begin(), spec.end(),
                    [](char c) { return std::isdigit(static_cast<unsigned char>(c)); })) {
      const std::size_t k = spec.size() > 6 ? 0 : std::stoul(spec);
      if (k < 1 || k > names.size()) {
        throw InputError(file, header_line,
                         fmt::format("{} {}: no column {} (the header has {}: {})", option, spec,
                                     spec, names.size(), listed));
      }
      return k - 1;
    }
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (LowerText(names[i]) == LowerText(Trim(spec))) return i;
    }
    throw InputError(file, header_line,
                     fmt::format("{} '{}': no such column (columns: {})", option, spec, listed));
  }
  for (const std::string& k : keywords) {
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (LowerText(names[i]).find(k) != std::string::npos) return i;
    }
  }
  if (required) {
    throw InputError(
        file, header_line,
        fmt::format("no {} column found (columns: {}); name it with {}", role, listed, option));
  }
  return std::string::npos;
}

LogTable ReadLogTable(const std::filesystem::path& file, bool growing, const std::string& kind,
                      const std::string& columns) {
  LogTable t;
  t.lines = ReadLines(file, growing, kind);
  const Layout layout = Detect(t.lines, file, columns);
  t.layout = layout.name, t.delim = layout.delim, t.decimal = layout.decimal;
  if (DataLines(t.lines, layout.delim, layout.decimal, &t.data) == 0) {  // (an MTS793 line alone)
    throw InputError(file, "",
                     fmt::format("no data found: expected rows of numbers separated "
                                 "by {} at the end of the file",
                                 layout.delim == '\t'  ? "tabs"
                                 : layout.delim == ' ' ? "blanks"
                                                       : std::string(1, layout.delim)));
  }
  const std::size_t cols = SplitLogLine(t.lines[t.data].text, layout.delim).size();
  const LogHeader header = FindHeader(t.lines, layout, t.data, cols, file);
  t.header = header.index;
  t.units_row = !header.units.empty();
  for (std::size_t i = layout.name == "mts793" ? 1 : 0; i < header.index; ++i) {
    if (!Blank(t.lines[i].text)) t.title.push_back(Trim(t.lines[i].text));
  }
  t.names.resize(cols);
  t.units.resize(cols);
  for (std::size_t i = 0; i < cols; ++i) {
    std::tie(t.names[i], t.units[i]) = NameAndUnit(header.cells[i]);
    if (t.units_row && !CleanUnit(header.units[i]).empty()) t.units[i] = CleanUnit(header.units[i]);
  }
  return t;
}

}  // namespace tubescope
