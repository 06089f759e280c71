#include "reports/measurement_report.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>

#include "analysis/fields/field_tracker.h"
#include "analysis/results/result_store.h"
#include "calibration/calibration.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"
#include "core/util/html.h"
#include "reports/field_frames.h"
#include "reports/measurement_tables.h"

namespace tubescope {
namespace fs = std::filesystem;

namespace {

// The stored strain's median window over the points with a strain (mm; NaN without).
double MedianWindow(const FrameField& f) {
  std::vector<double> w;
  for (const FieldPoint& p : f.points) {
    if (p.has_strain() && std::isfinite(p.strain_window_mm)) w.push_back(p.strain_window_mm);
  }
  if (w.empty()) return std::nan("");
  const auto mid = w.begin() + static_cast<std::ptrdiff_t>(w.size() / 2);
  std::nth_element(w.begin(), mid, w.end());
  return *mid;
}

std::string CsvCell(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string MdCell(const std::string& s) {
  std::string out;
  for (char c : s) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

}  // namespace

MeasurementReport BuildMeasurementReport(const TestRecord& record, Database& db,
                                         const MeasurementReportInputs& in) {
  if (!fs::is_regular_file(record.calibration_yaml_path())) {
    throw Error(record.calibration_yaml_path().string() +
                ": no calibration; run `tubescope calibrate` first");
  }
  const Calibration cal = Calibration::Load(record.calibration_yaml_path());
  const FieldFrames frames(record, db);
  const int ref = frames.frames().front().reference_frame;
  const auto cylinders = ResultStore(db).Cylinders(ref);
  const auto corrected = std::find_if(cylinders.begin(), cylinders.end(), [](const CylinderRow& c) {
    return c.method == Method::kCorrected;
  });
  if (corrected == cylinders.end()) {
    throw Error(fmt::format("{}: the reference frame {} has no corrected cylinder",
                            record.database_path().string(), ref));
  }
  ReferenceCylinder tube;
  tube.origin = Eigen::Vector3d(corrected->origin[0], corrected->origin[1], corrected->origin[2]);
  tube.axis =
      Eigen::Vector3d(corrected->axis[0], corrected->axis[1], corrected->axis[2]).normalized();
  tube.radius_mm = corrected->radius_mm;
  double scale = 0.;
  int pairs = 0;
  for (const PairCalibration& p : cal.pairs) {
    if (const CameraCalibration* l = cal.Camera(p.left))
      scale += ImageScaleMmPerPx(*l, tube), ++pairs;
  }
  scale = pairs > 0 ? scale / pairs : std::nan("");
  const FrameField last = frames.Load(frames.frames().back());
  const Eigen::Matrix3d R_sw =
      MakeFieldReference(ref, *corrected, record.rig()).specimen.T_specimen_world.linear();
  MeasurementReport r;
  r.record = record.root().string();
  r.software = in.software_version;
  r.tables = {CamerasTable(record.rig(), cal),
              PairsTable(cal, tube),
              AnalysisTable(in, scale, MedianWindow(last), ref),
              NoiseFloorTable(record, db, in),
              CylinderAgreementTable(record, db),
              PairBiasTable(record, db, R_sw)};
  return r;
}

std::string ToCsv(const ReportTable& t) {
  std::string out;
  for (std::size_t i = 0; i < t.columns.size(); ++i) out += (i ? "," : "") + CsvCell(t.columns[i]);
  out += "\n";
  for (const auto& row : t.rows) {
    for (std::size_t i = 0; i < row.size(); ++i) out += (i ? "," : "") + CsvCell(row[i]);
    out += "\n";
  }
  return out;
}

std::string ToMarkdown(const MeasurementReport& r) {
  std::string out = fmt::format(
      "# Measurement report\n\nRecord `{}`, fields made by TubeScope {}. The tables follow the "
      "iDICs Good Practices Guide for DIC (2018); every figure is read from the record.\n",
      r.record, r.software);
  for (const ReportTable& t : r.tables) {
    out += fmt::format("\n## {}\n\n", t.title);
    if (!t.rows.empty()) {
      out += "|";
      for (const std::string& c : t.columns) out += " " + MdCell(c) + " |";
      out += "\n|";
      for (std::size_t i = 0; i < t.columns.size(); ++i) out += " --- |";
      out += "\n";
      for (const auto& row : t.rows) {
        out += "|";
        for (const std::string& c : row) out += " " + MdCell(c) + " |";
        out += "\n";
      }
      out += "\n";
    }
    for (const std::string& n : t.notes) out += n + "\n\n";
  }
  return out;
}

std::string ToHtml(const MeasurementReport& r) {
  std::string h =
      "<h2>Measurement report</h2>\n<p>The tables of the iDICs Good Practices Guide for DIC "
      "(2018), from this record (also <code>tubescope measurement-report</code>: Markdown and "
      "CSV).</p>\n";
  for (const ReportTable& t : r.tables) {
    h += "<h3>" + HtmlEscape(t.title) + "</h3>\n";
    if (!t.rows.empty()) {
      h += "<table><tr>";
      for (const std::string& c : t.columns) h += "<th class=l>" + HtmlEscape(c) + "</th>";
      h += "</tr>\n";
      for (const auto& row : t.rows) {
        h += "<tr>";
        for (const std::string& c : row) h += "<td class=l>" + HtmlEscape(c) + "</td>";
        h += "</tr>\n";
      }
      h += "</table>\n";
    }
    for (const std::string& n : t.notes) h += "<p>" + HtmlEscape(n) + "</p>\n";
  }
  return h;
}

std::vector<fs::path> WriteMeasurementReport(const MeasurementReport& r, const fs::path& file) {
  std::vector<fs::path> csvs;
  for (const ReportTable& t : r.tables) {
    fs::path csv = file.parent_path() / (file.stem().string() + "_" + t.name + ".csv");
    WriteTextAtomically(csv, ToCsv(t));
    csvs.push_back(std::move(csv));
  }
  WriteTextAtomically(file, ToMarkdown(r));
  return csvs;
}

}  // namespace tubescope
