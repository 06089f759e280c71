#include "core/util/csv.h"

#include <charconv>
#include <cmath>
#include <fstream>

#include "core/util/error.h"

namespace tubescope {
namespace {

std::string Trim(std::string s) {
  const char* ws = " \t\r\n";
  s.erase(0, s.find_first_not_of(ws));
  s.erase(s.find_last_not_of(ws) + 1);
  return s;
}

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> cells;
  std::size_t start = 0;
  while (true) {
    std::size_t comma = line.find(',', start);
    cells.push_back(Trim(line.substr(start, comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return cells;
}

}  // namespace

CsvTable CsvTable::Read(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file, "", "cannot be read");
  CsvTable t;
  t.file_ = file;
  std::string line;
  int number = 0;
  bool have_header = false;
  while (std::getline(in, line)) {
    ++number;
    if (number == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // UTF-8 BOM
    if (Trim(line).empty()) continue;
    std::vector<std::string> cells = Split(line);
    if (!have_header) {
      t.header_ = cells;
      have_header = true;
      continue;
    }
    if (cells.size() != t.header_.size()) {
      throw InputError(file, number,
                       "expected " + std::to_string(t.header_.size()) +
                           " comma-separated values "
                           "(as in the header), got " +
                           std::to_string(cells.size()));
    }
    t.rows_.push_back(Row{number, std::move(cells)});
  }
  if (!have_header) throw InputError(file, 1, "empty file; expected a header line");
  return t;
}

std::size_t CsvTable::Column(const std::string& name) const {
  for (std::size_t i = 0; i < header_.size(); ++i) {
    if (header_[i] == name) return i;
  }
  throw InputError(file_, 1, "header has no column '" + name + "'");
}

double CsvTable::Number(const Row& row, std::size_t column) const {
  const std::string& cell = row.cells.at(column);
  double value = 0;
  auto [ptr, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), value);
  if (cell.empty() || ec != std::errc() || ptr != cell.data() + cell.size() ||
      !std::isfinite(value)) {
    throw InputError(file_, row.line,
                     "column '" + header_[column] + "': expected a number, got '" + cell + "'");
  }
  return value;
}

long long CsvTable::Integer(const Row& row, std::size_t column) const {
  const std::string& cell = row.cells.at(column);
  long long value = 0;
  auto [ptr, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), value);
  if (cell.empty() || ec != std::errc() || ptr != cell.data() + cell.size()) {
    throw InputError(file_, row.line,
                     "column '" + header_[column] + "': expected an integer, got '" + cell + "'");
  }
  return value;
}

}  // namespace tubescope
