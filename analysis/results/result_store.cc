#include "analysis/results/result_store.h"

#include "core/database/run_store.h"

namespace tubescope {

void ResultStore::ClearFrameResults(int frame) {
  for (const char* sql :
       {"DELETE FROM measurements WHERE frame = ?", "DELETE FROM stage_timings WHERE frame = ?",
        "DELETE FROM artifacts WHERE frame = ?", "DELETE FROM stagger WHERE frame = ?",
        "DELETE FROM stagger_estimates WHERE frame = ?", "DELETE FROM cylinders WHERE frame = ?"}) {
    db_.Execute(sql, frame);
  }
}

void ResultStore::CommitFrame(const FrameRows& r) {
  db_.Transaction([&] {
    ClearFrameResults(r.frame);
    Statement m = db_.Prepare(
        "INSERT INTO measurements (frame, height_mm, diameter_mm, method, estimator, "
        "fit_residual_mm, sigma_mm, sigma_calibration_mm, sigma_matching_mm, sigma_stagger_mm, "
        "sigma_fit_mm, flag) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    for (const Measurement& x : r.measurements) {
      const auto part = [&](double SigmaBudget::*p) -> std::optional<double> {
        return x.sigma ? std::optional<double>((*x.sigma).*p) : std::nullopt;
      };
      m.Bind(r.frame, x.height_mm, x.diameter_mm, ToString(x.method), ToString(x.estimator),
             x.fit_residual_mm, x.sigma ? std::optional<double>(x.sigma->Total()) : std::nullopt,
             part(&SigmaBudget::calibration_mm), part(&SigmaBudget::matching_mm),
             part(&SigmaBudget::stagger_mm), part(&SigmaBudget::fit_mm), x.flag)
          .Run();
    }
    Statement a = db_.Prepare(
        "INSERT INTO artifacts (frame, kind, path, point_count, face_count) "
        "VALUES (?, ?, ?, ?, ?)");
    for (const Artifact& x : r.artifacts) {
      a.Bind(r.frame, x.kind, x.path, x.point_count, x.face_count).Run();
    }
    Statement s = db_.Prepare(
        "INSERT INTO stagger (frame, pair, reference_pair, px_mm, pz_mm, rms_mm, "
        "huber_cost_mm, slices, sigma_px_mm, sigma_pz_mm) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    for (const Stagger& x : r.stagger) {
      s.Bind(r.frame, x.pair, x.reference_pair, x.px_mm, x.pz_mm, x.rms_mm, x.huber_cost_mm,
             x.slices, x.sigma_px_mm, x.sigma_pz_mm)
          .Run();
    }
    Statement e = db_.Prepare(
        "INSERT INTO stagger_estimates (frame, pair, method, px_mm, pz_mm, seconds) "
        "VALUES (?, ?, ?, ?, ?, ?)");
    for (const StaggerEstimateRow& x : r.stagger_estimates) {
      e.Bind(r.frame, x.pair, x.method, x.px_mm, x.pz_mm, x.seconds).Run();
    }
    Statement c = db_.Prepare(
        "INSERT INTO cylinders (frame, method, axis_x, axis_y, axis_z, origin_x, origin_y, "
        "origin_z, radius_mm, rms_mm, points, radius_sigma_mm) "
        "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    for (const CylinderRow& x : r.cylinders) {
      c.Bind(r.frame, ToString(x.method), x.axis[0], x.axis[1], x.axis[2], x.origin[0], x.origin[1],
             x.origin[2], x.radius_mm, x.rms_mm, x.points, x.radius_sigma_mm)
          .Run();
    }
    Statement t = db_.Prepare(
        "INSERT INTO stage_timings (run_id, frame, stage, seconds) VALUES (?, ?, ?, ?)");
    for (const StageTiming& x : r.timings) t.Bind(r.run_id, r.frame, x.stage, x.seconds).Run();
    RunStore(db_).SetFrameStatus(r.frame, FrameStatus::kDone, r.run_id, "", r.calibration_id);
  });
}

bool ResultStore::MarkFrameFailed(int frame, std::int64_t run_id, const std::string& reason) {
  bool kept = false;
  db_.Transaction([&] {
    RunStore runs(db_);
    const auto row = runs.Frame(frame);
    kept = row && row->status == FrameStatus::kDone;
    if (kept) {
      runs.SetRetryFailure(frame, run_id, reason);
    } else {
      ClearFrameResults(frame);
      runs.SetFrameStatus(frame, FrameStatus::kFailed, run_id, reason);
    }
  });
  return kept;
}

void ResultStore::ResetFrame(int frame) {
  db_.Transaction([&] {
    ClearFrameResults(frame);
    RunStore(db_).SetFrameStatus(frame, FrameStatus::kPending, std::nullopt, "");
  });
}

std::vector<Measurement> ResultStore::Measurements(std::optional<int> frame) const {
  const std::string sql =
      std::string(
          "SELECT frame, height_mm, diameter_mm, method, estimator, fit_residual_mm, "
          "sigma_mm, sigma_calibration_mm, sigma_matching_mm, sigma_stagger_mm, "
          "sigma_fit_mm, flag FROM measurements ") +
      (frame ? "WHERE frame = ? " : "") + "ORDER BY frame, height_mm, method, estimator";
  Statement st = db_.Prepare(sql.c_str());
  if (frame) st.Bind(*frame);
  std::vector<Measurement> out;
  while (st.Step()) {
    Measurement m;
    std::string method, estimator;
    std::optional<double> total;
    SigmaBudget b;
    std::optional<double> parts[4];
    st.Read(m.frame, m.height_mm, m.diameter_mm, method, estimator, m.fit_residual_mm, total,
            parts[0], parts[1], parts[2], parts[3], m.flag);
    if (total) {
      b.calibration_mm = parts[0].value_or(0.), b.matching_mm = parts[1].value_or(0.);
      b.stagger_mm = parts[2].value_or(0.), b.fit_mm = parts[3].value_or(0.);
      m.sigma = b;
    }
    m.method = ParseMethod(method);
    m.estimator = ParseEstimator(estimator);
    out.push_back(m);
  }
  return out;
}

std::vector<Artifact> ResultStore::Artifacts(int frame) const {
  Statement st = db_.Prepare(
      "SELECT kind, path, point_count, face_count FROM artifacts WHERE frame = ? ORDER BY kind");
  st.Bind(frame);
  std::vector<Artifact> out;
  while (st.Step()) {
    Artifact a;
    st.Read(a.kind, a.path, a.point_count, a.face_count);
    out.push_back(a);
  }
  return out;
}

std::vector<Stagger> ResultStore::FrameStagger(int frame) const {
  Statement st = db_.Prepare(
      "SELECT pair, reference_pair, px_mm, pz_mm, rms_mm, huber_cost_mm, slices, sigma_px_mm, "
      "sigma_pz_mm FROM stagger WHERE frame = ? ORDER BY pair");
  st.Bind(frame);
  std::vector<Stagger> out;
  while (st.Step()) {
    Stagger s;
    st.Read(s.pair, s.reference_pair, s.px_mm, s.pz_mm, s.rms_mm, s.huber_cost_mm, s.slices,
            s.sigma_px_mm, s.sigma_pz_mm);
    out.push_back(s);
  }
  return out;
}

std::vector<std::pair<int, StaggerEstimateRow>> ResultStore::StaggerEstimates() const {
  Statement st = db_.Prepare(
      "SELECT frame, pair, method, px_mm, pz_mm, seconds FROM stagger_estimates "
      "ORDER BY frame, pair, method");
  std::vector<std::pair<int, StaggerEstimateRow>> out;
  while (st.Step()) {
    int frame = 0;
    StaggerEstimateRow e;
    st.Read(frame, e.pair, e.method, e.px_mm, e.pz_mm, e.seconds);
    out.emplace_back(frame, e);
  }
  return out;
}

std::vector<CylinderRow> ResultStore::Cylinders(int frame) const {
  Statement st = db_.Prepare(
      "SELECT method, axis_x, axis_y, axis_z, origin_x, origin_y, origin_z, radius_mm, rms_mm, "
      "points, radius_sigma_mm FROM cylinders WHERE frame = ? ORDER BY method");
  st.Bind(frame);
  std::vector<CylinderRow> out;
  while (st.Step()) {
    CylinderRow c;
    std::string method;
    st.Read(method, c.axis[0], c.axis[1], c.axis[2], c.origin[0], c.origin[1], c.origin[2],
            c.radius_mm, c.rms_mm, c.points, c.radius_sigma_mm);
    c.method = ParseMethod(method);
    out.push_back(c);
  }
  return out;
}

void ResultStore::AddTiming(std::int64_t run_id, std::optional<int> frame,
                            const StageTiming& timing) {
  db_.Execute("INSERT INTO stage_timings (run_id, frame, stage, seconds) VALUES (?, ?, ?, ?)",
              run_id, frame, timing.stage, timing.seconds);
}

std::vector<StageTiming> ResultStore::Timings(std::int64_t run_id, std::optional<int> frame) const {
  Statement st = db_.Prepare(
      frame ? "SELECT stage, seconds FROM stage_timings WHERE run_id = ? AND frame = ? "
              "ORDER BY rowid"
            : "SELECT stage, seconds FROM stage_timings WHERE run_id = ? AND frame IS NULL "
              "ORDER BY rowid");
  if (frame) {
    st.Bind(run_id, *frame);
  } else {
    st.Bind(run_id);
  }
  std::vector<StageTiming> out;
  while (st.Step()) {
    StageTiming t;
    st.Read(t.stage, t.seconds);
    out.push_back(t);
  }
  return out;
}

}  // namespace tubescope
