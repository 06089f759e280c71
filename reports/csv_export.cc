#include "reports/csv_export.h"

#include "analysis/results/result_store.h"
#include "core/database/run_store.h"

#include <cmath>
#include <map>
#include <optional>

#include <fmt/core.h>

#include "core/util/atomic_file.h"

namespace tubescope {
namespace {

std::string Num(std::optional<double> v, int digits = 3) {
  return v ? fmt::format("{:.{}f}", *v, digits) : "";
}

// A text field as RFC 4180 writes it: quoted where it holds a comma, a quote or a line break.
std::string Field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

}  // namespace

std::string ExportCsv(Database& db, const std::vector<LaserReading>& laser,
                      const MatchOptions& match) {
  std::string out =
      "frame,timestamp_s,height_mm,diameter_mm,diameter_estimator,diameter_fit_mm,"
      "uncorrected_diameter_mm,uncorrected_fit_mm,stagger_px_mm,stagger_pz_mm,stagger_rms_mm,"
      "cylinder_rms_mm,fit_rms_mm,laser_diameter_mm,error_mm,uncorrected_error_mm,"
      "retry_failed,diameter_sigma_mm,diameter_fit_sigma_mm,stagger_sigma_px_mm,"
      "stagger_sigma_pz_mm,sigma_dominant,diameter_flag\n";
  std::map<int, std::map<double, std::map<std::pair<Method, Estimator>, Measurement>>> by_frame;
  const RunStore runs(db);
  const ResultStore results(db);
  for (const Measurement& m : results.Measurements()) {
    by_frame[m.frame][m.height_mm][{m.method, m.estimator}] = m;
  }
  for (const FrameRow& f : runs.Frames()) {
    if (f.status != FrameStatus::kDone) continue;
    // The first moved pair's shift (by pair name); every pair's is in the database.
    const std::vector<Stagger> staggers = results.FrameStagger(f.frame);
    const Stagger* stagger = staggers.empty() ? nullptr : &staggers.front();
    for (const auto& [h, ms] : by_frame[f.frame]) {
      auto get = [&](Method m, Estimator e) -> const Measurement* {
        const auto it = ms.find({m, e});
        return it == ms.end() ? nullptr : &it->second;
      };
      const Measurement* cm = get(Method::kCorrected, Estimator::kMesh);
      const Measurement* cf = get(Method::kCorrected, Estimator::kFit);
      const Measurement* um = get(Method::kUncorrected, Estimator::kMesh);
      const Measurement* uf = get(Method::kUncorrected, Estimator::kFit);
      const Measurement* main = cm ? cm : cf;
      const Measurement* unc = um ? um : uf;
      if (!main) continue;
      const std::optional<double> ref = ReferenceAt(laser, f.timestamp_s, h, match);
      auto value = [](const Measurement* m) {
        return m ? std::optional<double>(m->diameter_mm) : std::nullopt;
      };
      auto error = [&](const Measurement* m) {
        return m && ref ? std::optional<double>(m->diameter_mm - *ref) : std::nullopt;
      };
      auto sigma = [](const Measurement* m) {
        return m && m->sigma ? std::optional<double>(m->sigma->Total()) : std::nullopt;
      };
      out += fmt::format(
          "{},{:.3f},{:g},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", f.frame,
          f.timestamp_s, h, Num(main->diameter_mm), cm ? "mesh" : "fit", Num(value(cf)),
          Num(value(unc)), Num(value(uf)), stagger ? Num(stagger->px_mm) : "",
          stagger ? Num(stagger->pz_mm) : "", stagger ? Num(stagger->rms_mm) : "",
          cm ? Num(cm->fit_residual_mm) : "", cf ? Num(cf->fit_residual_mm) : "", Num(ref),
          Num(error(main)), Num(error(unc)), f.retry_failure.empty() ? 0 : 1,
          Num(sigma(main), 4), Num(sigma(cf), 4), stagger ? Num(stagger->sigma_px_mm, 4) : "",
          stagger ? Num(stagger->sigma_pz_mm, 4) : "",
          main->sigma ? main->sigma->Dominant() : "", Field(main->flag));
    }
  }
  return out;
}

int WriteExportCsv(const TestRecord& record, Database& db, const std::filesystem::path& file,
                   const MatchOptions& match) {
  const auto laser = record.LaserReadings();
  const std::string csv = ExportCsv(db, laser ? *laser : std::vector<LaserReading>{}, match);
  WriteTextAtomically(file, csv);
  int rows = -1;
  for (char c : csv) rows += c == '\n';
  return rows;
}

std::string FormatMetricsTable(const std::vector<SectionMetrics>& metrics) {
  std::string s =
      fmt::format("{:>10} {:<12} {:<9} {:>7} {:>9} {:>9} {:>8} {:>9}\n", "height mm", "method",
                  "estimator", "frames", "M mm", "MAE mm", "MRE %", "RMSE mm");
  for (const SectionMetrics& m : metrics) {
    const std::string h = std::isnan(m.height_mm) ? "all" : fmt::format("{:g}", m.height_mm);
    if (m.matched == 0) {
      s += fmt::format("{:>10} {:<12} {:<9} {:>7} {:>9}\n", h, ToString(m.method),
                       ToString(m.estimator), 0, "no reference");
      continue;
    }
    s += fmt::format("{:>10} {:<12} {:<9} {:>7} {:>9.3f} {:>9.3f} {:>8.3f} {:>9.3f}\n", h,
                     ToString(m.method), ToString(m.estimator), m.matched, m.max_abs_mm, m.mae_mm,
                     m.mre_percent, m.rmse_mm);
  }
  return s;
}

}  // namespace tubescope
