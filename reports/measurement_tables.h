// The measurement report's tables (measurement_report.h), each from the record's own data.
#pragma once

#include <vector>

#include "analysis/fields/frame_field.h"
#include "calibration/calibration.h"
#include "core/database/database.h"
#include "core/record/measurement.h"
#include "core/record/test_record.h"
#include "reports/measurement_report.h"

namespace tubescope {

// The reference frame's fitted cylinder (world) the geometry is measured against.
struct ReferenceCylinder {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero(), axis = Eigen::Vector3d::UnitY();
  double radius_mm = 0.;
};

// `v` with `digits` decimals; "" for NaN (a cell without a value).
std::string Fixed(double v, int digits);

// A camera's distance from the tube's nearest surface (mm) and its image scale there (mm/px).
double StandOffMm(const CameraCalibration& camera, const ReferenceCylinder& tube);
double ImageScaleMmPerPx(const CameraCalibration& camera, const ReferenceCylinder& tube);

// Per camera: image size, focal lengths, principal point, k1, the calibration's RMS.
ReportTable CamerasTable(const Rig& rig, const Calibration& cal);
// Per pair: baseline, stereo angle, stand-off to the tube, field of view and image scale there.
ReportTable PairsTable(const Calibration& cal, const ReferenceCylinder& tube);
// The analysis settings of the run that made the fields; `scale_mm_per_px` the pairs' mean
// image scale at the tube (sizes in mm beside px), `window_mm` the stored strain's median window.
ReportTable AnalysisTable(const MeasurementReportInputs& in, double scale_mm_per_px,
                          double window_mm, int reference_frame);
// The noise floor of the stationary frames (or a note saying how to get it).
ReportTable NoiseFloorTable(const TestRecord& record, Database& db,
                            const MeasurementReportInputs& in);
// Per frame with a field: every pair's points about one cylinder before and after the stagger
// correction (RMS), and the largest shift applied.
ReportTable CylinderAgreementTable(const TestRecord& record, Database& db);
// Per frame with a field and each overlapping pair: the pairs' radial bias before and after the
// stagger correction.
ReportTable PairBiasTable(const TestRecord& record, Database& db, const Eigen::Matrix3d& R_sw);

}  // namespace tubescope
