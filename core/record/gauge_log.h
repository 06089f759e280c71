// A strain gauge data logger's export (docs/tracking.md, "Against real gauges"): a time column and one column per
// physical gauge, read as the controller log is (log_table.h: title lines, a units row or units
// in the header, any separator and decimal mark), each gauge's strain converted to mm/mm (µε,
// ue, microstrain, µm/m, mm/mm, m/m, %). A channel is a column with a strain unit (or with none
// when a default unit is given); the logger's other columns (load, temperature) are left out.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace tubescope {

struct GaugeChannel {
  std::string name, unit;      // as in the file's header
  std::vector<double> strain;  // mm/mm per sample; NaN where the cell is empty or not a number
};

struct GaugeLog {
  std::string source, layout;
  std::vector<std::string> title;
  std::string time_column, time_unit;
  std::vector<double> time_s;  // the logger's clock, in time order
  std::vector<GaugeChannel> channels;
};

struct GaugeLogColumns {
  std::string time;  // a header name or 1-based index; empty: the column named like "time"
  // The unit of columns the file gives none (µε, mm/mm, ...); empty: such columns are no channel.
  std::string default_unit;
};

// Throws InputError naming the file (and line, column or unit) and what was expected: no time
// column, no strain channel, an unknown unit, time going backwards.
GaugeLog ReadGaugeLog(const std::filesystem::path& file, const GaugeLogColumns& columns = {});

// A channel's strain at the cameras' time t (logger time t - offset_s), linear between samples;
// NaN outside the log or beside an empty sample.
double ChannelAt(const GaugeLog& log, std::size_t channel, double t_camera_s, double offset_s);

}  // namespace tubescope
