// Minimal reader for the record's numeric CSV files (frames/index.csv, reference/laser.csv):
// comma-separated, one header line, no quoting. Errors name the file and line.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace tubescope {

class CsvTable {
 public:
  // Reads the whole file; throws InputError if it cannot be read or has no header.
  static CsvTable Read(const std::filesystem::path& file);

  struct Row {
    int line = 0;  // 1-based line number in the file
    std::vector<std::string> cells;
  };

  const std::filesystem::path& file() const { return file_; }
  const std::vector<std::string>& header() const { return header_; }
  const std::vector<Row>& rows() const { return rows_; }

  // Column index of `name`; throws InputError naming the header line if absent.
  std::size_t Column(const std::string& name) const;
  // Cell parsed as a number / integer; throws InputError "<file>:<line>: column ..." on failure.
  double Number(const Row& row, std::size_t column) const;
  long long Integer(const Row& row, std::size_t column) const;

 private:
  std::filesystem::path file_;
  std::vector<std::string> header_;
  std::vector<Row> rows_;
};

}  // namespace tubescope
