#include "analysis/results/field_store.h"

#include "core/database/run_store.h"

namespace tubescope {
namespace {

std::vector<FieldFrameRow> ReadFrames(Database& db, std::optional<int> frame) {
  const std::string sql =
      std::string(
          "SELECT frame, reference_frame, run_id, frame_run_id, signature, path, points, "
          "followed, with_strain, peak_e_hoop, peak_height_mm, peak_angle_deg, seconds, "
          "reference_updates, reanchors FROM field_frames ") +
      (frame ? "WHERE frame = ? " : "") + "ORDER BY frame";
  Statement st = db.Prepare(sql.c_str());
  if (frame) st.Bind(*frame);
  std::vector<FieldFrameRow> out;
  while (st.Step()) {
    FieldFrameRow r;
    st.Read(r.frame, r.reference_frame, r.run_id, r.frame_run_id, r.signature, r.path, r.points,
            r.followed, r.with_strain, r.peak_e_hoop, r.peak_height_mm, r.peak_angle_deg,
            r.seconds, r.reference_updates, r.reanchors);
    out.push_back(std::move(r));
  }
  for (FieldFrameRow& r : out) {
    Statement cams = db.Prepare(
        "SELECT camera, tracked, lost, median_zncc, reference_frame FROM field_cameras "
        "WHERE frame = ? "
        "ORDER BY camera");
    cams.Bind(r.frame);
    while (cams.Step()) {
      FieldCameraRow c;
      std::optional<int> reference;
      cams.Read(c.camera, c.tracked, c.lost, c.median_zncc, reference);
      c.reference_frame = reference.value_or(r.reference_frame);
      r.cameras.push_back(c);
    }
  }
  return out;
}

}  // namespace

void FieldStore::Commit(const FieldFrameRow& r) {
  db_.Transaction([&] {
    db_.Execute("DELETE FROM field_frames WHERE frame = ?", r.frame);
    db_.Execute(
        "INSERT INTO field_frames (frame, reference_frame, run_id, frame_run_id, signature, "
        "path, points, followed, with_strain, peak_e_hoop, peak_height_mm, peak_angle_deg, "
        "seconds, reference_updates, reanchors, updated_utc) "
        "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
        r.frame, r.reference_frame, r.run_id, r.frame_run_id, r.signature, r.path, r.points,
        r.followed, r.with_strain, r.peak_e_hoop, r.peak_height_mm, r.peak_angle_deg, r.seconds,
        r.reference_updates, r.reanchors, NowUtc());
    Statement c = db_.Prepare(
        "INSERT INTO field_cameras (frame, camera, tracked, lost, median_zncc, reference_frame) "
        "VALUES (?, ?, ?, ?, ?, ?)");
    for (const FieldCameraRow& x : r.cameras) {
      c.Bind(r.frame, x.camera, x.tracked, x.lost, x.median_zncc, x.reference_frame).Run();
    }
  });
}

std::vector<FieldFrameRow> FieldStore::Frames() const { return ReadFrames(db_, std::nullopt); }

std::optional<FieldFrameRow> FieldStore::Frame(int frame) const {
  auto rows = ReadFrames(db_, frame);
  if (rows.empty()) return std::nullopt;
  return rows.front();
}

std::optional<int> FieldStore::LatestBefore(int before, int first,
                                            const std::string& signature) const {
  Statement st = db_.Prepare(
      "SELECT MAX(frame) FROM field_frames WHERE frame < ? AND frame >= ? AND signature = ?");
  st.Bind(before, first, signature);
  std::optional<int> frame;
  if (st.Step()) st.Read(frame);
  return frame;
}

}  // namespace tubescope
