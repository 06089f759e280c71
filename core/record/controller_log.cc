#include "core/record/load_history.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <tuple>

#include <fmt/core.h>

#include "core/record/log_table.h"
#include "core/util/error.h"

namespace tubescope {

std::optional<double> UnitFactor(const std::string& quantity, const std::string& unit_in) {
  const std::string u = LowerText(CleanUnit(unit_in));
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
        {"klbf", 4.4482216152605}}},
      {"strain",
       {{"ue", 1e-6},
        {"µε", 1e-6},
        {"με", 1e-6},
        {"µe", 1e-6},
        {"microstrain", 1e-6},
        {"um/m", 1e-6},
        {"µm/m", 1e-6},
        {"mm/mm", 1.},
        {"m/m", 1.},
        {"in/in", 1.},
        {"%", 0.01}}}};
  const auto q = kUnits.find(quantity);
  if (q == kUnits.end()) return std::nullopt;
  const auto f = q->second.find(u);
  if (f == q->second.end()) return std::nullopt;
  return f->second;
}

namespace {

// The chosen columns and the factors that take their units to s, mm and kN.
struct LogColumns {
  std::size_t time, displacement, load, cycle;
  double time_factor = 1., displacement_factor = 1., load_factor = 1.;
};

LogColumns ChooseColumns(const std::vector<std::string>& names,
                         const std::vector<std::string>& units, bool units_row,
                         const LoadColumns& want, const std::filesystem::path& file, int hl) {
  LogColumns c;
  c.time = PickLogColumn(names, want.time, {"time"}, "time", "--time", true, file, hl);
  c.displacement =
      PickLogColumn(names, want.displacement,
                    {"displacement", "disp", "position", "stroke", "extension", "deflection"},
                    "displacement", "--displacement", true, file, hl);
  c.load = PickLogColumn(names, want.load, {"load", "force"}, "load", "--load", false, file, hl);
  c.cycle =
      PickLogColumn(names, want.cycle, {"cycle", "count"}, "cycle", "--cycle", false, file, hl);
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

// The samples of the data lines from `t.data` on, in s, mm and kN; time must not go backwards.
void ReadSamples(const LogTable& t, const LogColumns& c, const std::filesystem::path& file,
                 LoadHistory& out) {
  for (std::size_t i = t.data; i < t.lines.size(); ++i) {
    const LogLine& line = t.lines[i];
    const auto cells = SplitLogLine(line.text, t.delim);
    if (cells.size() < 2) continue;  // blank
    double time = 0., d = 0., v = 0.;
    ParseLogNumber(cells[c.time], t.decimal, &time);
    ParseLogNumber(cells[c.displacement], t.decimal, &d);
    LoadSample s{time * c.time_factor, d * c.displacement_factor, std::nullopt, std::nullopt};
    if (c.load != std::string::npos && ParseLogNumber(cells[c.load], t.decimal, &v)) {
      s.load_kN = v * c.load_factor;
    }
    if (c.cycle != std::string::npos && ParseLogNumber(cells[c.cycle], t.decimal, &v) &&
        std::abs(v) < 1e9) {
      s.cycle = static_cast<int>(std::lround(v));
    }
    if (!out.samples.empty() && s.time_s < out.samples.back().time_s) {
      throw InputError(
          file, line.number,
          fmt::format("time goes backwards ({} after {} in column '{}'): expected "
                      "one test run in time order",
                      cells[c.time], out.samples.back().time_s / c.time_factor, t.names[c.time]));
    }
    out.samples.push_back(s);
  }
}

}  // namespace

LoadHistory ReadControllerLog(const std::filesystem::path& file, const LoadColumns& want,
                              bool growing) {
  const LogTable t = ReadLogTable(file, growing, "controller log", "time, displacement, ...");
  LoadHistory out;
  out.source = file.filename().string();
  out.layout = t.layout;
  out.title = t.title;
  const LogColumns c =
      ChooseColumns(t.names, t.units, t.units_row, want, file, t.lines[t.header].number);
  out.time_column = t.names[c.time], out.time_unit = t.units[c.time];
  out.displacement_column = t.names[c.displacement];
  out.displacement_unit = t.units[c.displacement];
  if (c.load != std::string::npos) {
    out.load_column = t.names[c.load], out.load_unit = t.units[c.load];
  }
  if (c.cycle != std::string::npos) out.cycle_column = t.names[c.cycle];
  ReadSamples(t, c, file, out);
  return out;
}

}  // namespace tubescope
