// A logger's export read as a table, as it comes (docs/load-history.md): title lines before the
// header, a units row under it or units in the header ("Load (kN)"), comma, tab, semicolon or
// space separated, quoted or not, decimal point or comma, MTS 793's "MTS793|MPT|..." first line
// naming its separators. The controller log (load_history.h) and the strain gauge logger's
// export (gauge_log.h) are read through it.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace tubescope {

struct LogLine {
  int number = 0;  // 1-based
  std::string text;
};

struct LogTable {
  std::string layout = "table";  // "mts793", "table" (header [+ units row] + data)
  char delim = ',', decimal = '.';
  std::vector<LogLine> lines;      // every line of the file
  std::size_t data = 0;            // index of the first data line (rows of numbers to the end)
  std::size_t header = 0;          // index of the header line
  bool units_row = false;          // a units row between the header and the data
  std::vector<std::string> title;  // the lines above the header
  std::vector<std::string> names;  // per column, without its unit
  std::vector<std::string> units;  // per column: the units row's, else the header's ("" none)
};

// Throws InputError naming the file (and line) and what was expected. `kind` names the file in
// messages ("controller log"); `columns` says what a data row holds ("time, displacement, ...").
// `growing`: the file is still being written, so a last line without its newline is left out.
LogTable ReadLogTable(const std::filesystem::path& file, bool growing, const std::string& kind,
                      const std::string& columns);

// A data line's cells, and a cell as a finite number (false where it is not one).
std::vector<std::string> SplitLogLine(const std::string& s, char delim);
bool ParseLogNumber(std::string cell, char decimal, double* value);
std::string LowerText(std::string s);
// "(kN)", "[kN]", " kN " -> "kN".
std::string CleanUnit(std::string u);

// The column `spec` names (a header name, case-insensitive, or a 1-based index), else the first
// whose name holds one of `keywords`; npos where none is found and `required` is false. Throws
// InputError naming `option` and listing the columns.
std::size_t PickLogColumn(const std::vector<std::string>& names, const std::string& spec,
                          const std::vector<std::string>& keywords, const std::string& role,
                          const std::string& option, bool required,
                          const std::filesystem::path& file, int header_line);

}  // namespace tubescope
