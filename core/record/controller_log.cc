#include "core/record/load_history.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <tuple>

#include <fmt/core.h>

#include "core/util/error.h"

namespace tubescope {
namespace {

struct Line {
  int number = 0;  // 1-based
  std::string text;
};

std::string Trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// `growing`: a last line without its newline is still being written and is left out.
std::vector<Line> ReadLines(const std::filesystem::path& file, bool growing) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file, "", "cannot read the controller log");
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

// Cells of one line: `delim` separated ("" quotes, "" inside them for one "), or runs of
// blanks for ' '.
std::vector<std::string> Split(const std::string& s, char delim) {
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

bool ParseNumber(std::string cell, char decimal, double* value) {
  cell = Trim(cell);
  if (cell.empty()) return false;
  if (decimal == ',') std::replace(cell.begin(), cell.end(), ',', '.');
  char* end = nullptr;
  *value = std::strtod(cell.c_str(), &end);
  return end == cell.c_str() + cell.size() && std::isfinite(*value);
}

bool AllNumbers(const std::vector<std::string>& cells, char decimal) {
  double v = 0.;
  for (const std::string& c : cells) {
    if (!ParseNumber(c, decimal, &v)) return false;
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
    const auto cells = Split(lines[i - 1].text, delim);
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

std::string CleanUnit(std::string u) {
  u = Trim(u);
  if (u.size() >= 2 &&
      ((u.front() == '(' && u.back() == ')') || (u.front() == '[' && u.back() == ']'))) {
    u = Trim(u.substr(1, u.size() - 2));
  }
  return u;
}

bool LooksLikeUnits(const std::vector<std::string>& cells) {
  int known = 0;
  for (const std::string& c : cells) {
    const std::string u = CleanUnit(c);
    if (u.empty()) continue;
    if (UnitFactor("time", u) || UnitFactor("displacement", u) || UnitFactor("load", u) ||
        c.front() == '(' || c.front() == '[') {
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
  const auto f = Split(lines[0].text, '|');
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

Layout Detect(const std::vector<Line>& lines, const std::filesystem::path& file) {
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
                     "no data found: expected rows of numbers (time, displacement, "
                     "...) separated by commas, tabs, semicolons or blanks at the "
                     "end of the file");
  }
  return best;
}

std::size_t PickColumn(const std::vector<std::string>& names, const std::string& spec,
                       const std::vector<std::string>& keywords, const std::string& role,
                       const std::string& option, bool required, const std::filesystem::path& file,
                       int header_line) {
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
      if (Lower(names[i]) == Lower(Trim(spec))) return i;
    }
    throw InputError(file, header_line,
                     fmt::format("{} '{}': no such column (columns: {})", option, spec, listed));
  }
  for (const std::string& k : keywords) {
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (Lower(names[i]).find(k) != std::string::npos) return i;
    }
  }
  if (required) {
    throw InputError(
        file, header_line,
        fmt::format("no {} column found (columns: {}); name it with {}", role, listed, option));
  }
  return std::string::npos;
}

}  // namespace

std::optional<double> UnitFactor(const std::string& quantity, const std::string& unit_in) {
  const std::string u = Lower(CleanUnit(unit_in));
  static const std::map<std::string, std::map<std::string, double>> kUnits = {
      {"time",
       {{"s", 1.},
        {"sec", 1.},
        {"secs", 1.},
        {"second", 1.},
        {"seconds", 1.},
        {"ms", 1e-3},
        {"msec", 1e-3},
        {"min", 60.},
        {"h", 3600.},
        {"hr", 3600.},
        {"hour", 3600.},
        {"hours", 3600.}}},
      {"displacement",
       {{"mm", 1.},
        {"cm", 10.},
        {"m", 1000.},
        {"um", 1e-3},
        {"µm", 1e-3},
        {"in", 25.4},
        {"inch", 25.4},
        {"inches", 25.4}}},
      {"load",
       {{"kn", 1.},
        {"n", 1e-3},
        {"mn", 1e3},
        {"lbf", 4.4482216152605e-3},
        {"lb", 4.4482216152605e-3},
        {"kip", 4.4482216152605},
        {"kips", 4.4482216152605},
        {"klbf", 4.4482216152605}}}};
  const auto q = kUnits.find(quantity);
  if (q == kUnits.end()) return std::nullopt;
  const auto f = q->second.find(u);
  if (f == q->second.end()) return std::nullopt;
  return f->second;
}

namespace {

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
  out.cells = Split(lines[h - 1].text, layout.delim);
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
    if (above > 0 && Split(lines[above - 1].text, layout.delim).size() == cols) {
      out.units = out.cells;
      out.index = above - 1;
      out.cells = Split(lines[out.index].text, layout.delim);
    }
  }
  return out;
}

// The chosen columns and the factors that take their units to s, mm and kN.
struct LogColumns {
  std::size_t time, displacement, load, cycle;
  double time_factor = 1., displacement_factor = 1., load_factor = 1.;
};

LogColumns ChooseColumns(const std::vector<std::string>& names,
                         const std::vector<std::string>& units, bool units_row,
                         const LoadColumns& want, const std::filesystem::path& file, int hl) {
  LogColumns c;
  c.time = PickColumn(names, want.time, {"time"}, "time", "--time", true, file, hl);
  c.displacement =
      PickColumn(names, want.displacement,
                 {"displacement", "disp", "position", "stroke", "extension", "deflection"},
                 "displacement", "--displacement", true, file, hl);
  c.load = PickColumn(names, want.load, {"load", "force"}, "load", "--load", false, file, hl);
  c.cycle = PickColumn(names, want.cycle, {"cycle", "count"}, "cycle", "--cycle", false, file, hl);
  auto factor = [&](std::size_t k, const std::string& quantity, const char* expected) {
    const std::string& u = units[k];
    if (u.empty()) return 1.;  // not given: s, mm, kN (docs/load-history.md)
    const auto f = UnitFactor(quantity, u);
    if (!f) {
      throw InputError(file, units_row ? hl + 1 : hl,
                       fmt::format("column '{}': unknown {} unit '{}' (expected {})", names[k],
                                   quantity, u, expected));
    }
    return *f;
  };
  c.time_factor = factor(c.time, "time", "s, ms, min or h");
  c.displacement_factor = factor(c.displacement, "displacement", "mm, cm, m, um or in");
  c.load_factor =
      c.load == std::string::npos ? 1. : factor(c.load, "load", "N, kN, MN, lbf or kip");
  return c;
}

// The samples of the data lines from `data` on, in s, mm and kN; time must not go backwards.
void ReadSamples(const std::vector<Line>& lines, std::size_t data, const Layout& layout,
                 const LogColumns& c, const std::vector<std::string>& names,
                 const std::filesystem::path& file, LoadHistory& out) {
  for (std::size_t i = data; i < lines.size(); ++i) {
    if (Blank(lines[i].text)) continue;
    const auto cells = Split(lines[i].text, layout.delim);
    double t = 0., d = 0., v = 0.;
    ParseNumber(cells[c.time], layout.decimal, &t);
    ParseNumber(cells[c.displacement], layout.decimal, &d);
    LoadSample s{t * c.time_factor, d * c.displacement_factor, std::nullopt, std::nullopt};
    if (c.load != std::string::npos && ParseNumber(cells[c.load], layout.decimal, &v)) {
      s.load_kN = v * c.load_factor;
    }
    if (c.cycle != std::string::npos && ParseNumber(cells[c.cycle], layout.decimal, &v) &&
        std::abs(v) < 1e9) {
      s.cycle = static_cast<int>(std::lround(v));
    }
    if (!out.samples.empty() && s.time_s < out.samples.back().time_s) {
      throw InputError(
          file, lines[i].number,
          fmt::format("time goes backwards ({} after {} in column '{}'): expected "
                      "one test run in time order",
                      cells[c.time], out.samples.back().time_s / c.time_factor, names[c.time]));
    }
    out.samples.push_back(s);
  }
}

}  // namespace

LoadHistory ReadControllerLog(const std::filesystem::path& file, const LoadColumns& want,
                              bool growing) {
  const std::vector<Line> lines = ReadLines(file, growing);
  const Layout layout = Detect(lines, file);
  std::size_t data = 0;
  if (DataLines(lines, layout.delim, layout.decimal, &data) == 0) {  // (an MTS793 line alone)
    throw InputError(file, "",
                     fmt::format("no data found: expected rows of numbers separated "
                                 "by {} at the end of the file",
                                 layout.delim == '\t'  ? "tabs"
                                 : layout.delim == ' ' ? "blanks"
                                                       : std::string(1, layout.delim)));
  }
  const std::size_t cols = Split(lines[data].text, layout.delim).size();
  const LogHeader header = FindHeader(lines, layout, data, cols, file);
  LoadHistory out;
  out.source = file.filename().string();
  out.layout = layout.name;
  for (std::size_t i = layout.name == "mts793" ? 1 : 0; i < header.index; ++i) {
    if (!Blank(lines[i].text)) out.title.push_back(Trim(lines[i].text));
  }
  std::vector<std::string> names(cols), header_units(cols);
  for (std::size_t i = 0; i < cols; ++i) {
    std::tie(names[i], header_units[i]) = NameAndUnit(header.cells[i]);
    if (!header.units.empty() && !CleanUnit(header.units[i]).empty()) {
      header_units[i] = CleanUnit(header.units[i]);
    }
  }
  const LogColumns c = ChooseColumns(names, header_units, !header.units.empty(), want, file,
                                     lines[header.index].number);
  out.time_column = names[c.time], out.time_unit = header_units[c.time];
  out.displacement_column = names[c.displacement];
  out.displacement_unit = header_units[c.displacement];
  if (c.load != std::string::npos) {
    out.load_column = names[c.load], out.load_unit = header_units[c.load];
  }
  if (c.cycle != std::string::npos) out.cycle_column = names[c.cycle];
  ReadSamples(lines, data, layout, c, names, file, out);
  return out;
}

}  // namespace tubescope
