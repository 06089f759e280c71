#include "reports/measurement_tables.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>

namespace tubescope {
namespace {

double Deg(double rad) { return rad * 180. / M_PI; }

}  // namespace

std::string Fixed(double v, int digits) {
  return std::isfinite(v) ? fmt::format("{:.{}f}", v, digits) : "";
}

double StandOffMm(const CameraCalibration& c, const ReferenceCylinder& tube) {
  const Eigen::Vector3d d = c.T_world_cam.translation() - tube.origin;
  return (d - d.dot(tube.axis) * tube.axis).norm() - tube.radius_mm;
}

double ImageScaleMmPerPx(const CameraCalibration& c, const ReferenceCylinder& tube) {
  return StandOffMm(c, tube) / c.K.at<double>(0, 0);
}

ReportTable CamerasTable(const Rig& rig, const Calibration& cal) {
  ReportTable t;
  t.name = "cameras";
  t.title = "Cameras and lenses";
  t.columns = {"camera", "serial", "pair",  "side", "image_px",          "fx_px",
               "fy_px",  "cx_px",  "cy_px", "k1",   "calibration_rms_px"};
  for (const Camera& cam : rig.cameras) {
    const CameraCalibration* c = cal.Camera(cam.id);
    if (!c) continue;
    t.rows.push_back({cam.id, cam.serial, cam.pair, ToString(cam.side),
                      fmt::format("{}x{}", c->image_size.width, c->image_size.height),
                      Fixed(c->K.at<double>(0, 0), 1), Fixed(c->K.at<double>(1, 1), 1),
                      Fixed(c->K.at<double>(0, 2), 1), Fixed(c->K.at<double>(1, 2), 1),
                      Fixed(c->dist.at<double>(0, 0), 4), Fixed(c->rms_px, 3)});
  }
  t.notes = {
      "Focal lengths in pixels, from the calibration (results/calibration.yaml). A lens's focal "
      "length in mm is fx times the sensor's pixel pitch, which the record does not hold."};
  return t;
}

ReportTable PairsTable(const Calibration& cal, const ReferenceCylinder& tube) {
  ReportTable t;
  t.name = "pairs";
  t.title = "Stereo geometry";
  t.columns = {"pair",
               "baseline_mm",
               "stereo_angle_deg",
               "stand_off_mm",
               "field_of_view_mm",
               "image_scale_mm_per_px",
               "calibration_rms_px"};
  for (const PairCalibration& p : cal.pairs) {
    const CameraCalibration *l = cal.Camera(p.left), *r = cal.Camera(p.right);
    if (!l || !r) continue;
    const Eigen::Vector3d zl = l->T_world_cam.linear().col(2), zr = r->T_world_cam.linear().col(2);
    const double angle = Deg(std::acos(std::clamp(zl.dot(zr), -1., 1.)));
    const double d = StandOffMm(*l, tube);
    const double fx = l->K.at<double>(0, 0), fy = l->K.at<double>(1, 1);
    const std::string fov =
        fmt::format("{:.0f} x {:.0f}", l->image_size.width * d / fx, l->image_size.height * d / fy);
    t.rows.push_back({p.id, Fixed(p.baseline_mm, 1), Fixed(angle, 1), Fixed(d, 0), fov,
                      Fixed(d / fx, 4), Fixed(p.rms_px, 3)});
  }
  t.notes = {fmt::format(
      "Measured from the left camera against the reference frame's fitted cylinder (radius "
      "{:.1f} mm): the stand-off is the camera's distance from the tube's nearest surface, the "
      "field of view and the image scale are the image's at that distance. The stereo angle is "
      "the angle between the two cameras' optical axes.",
      tube.radius_mm)};
  return t;
}

ReportTable AnalysisTable(const MeasurementReportInputs& in, double scale, double window_mm,
                          int reference_frame) {
  const FieldOptions& o = in.fields;
  const int subset = 2 * o.track.subset_radius + 1;
  ReportTable t;
  t.name = "analysis";
  t.title = "Analysis settings";
  t.columns = {"setting", "value"};
  const double vsg = 2. * window_mm + subset * scale;
  t.rows = {
      {"DIC software", "TubeScope " + in.software_version},
      {"image filtering",
       fmt::format("Gaussian, sigma {:.2f} px, both images", o.track.prefilter_sigma_px)},
      {"subset size", fmt::format("{} px ({:.1f} mm)", subset, subset * scale)},
      {"step", fmt::format("{} px ({:.1f} mm), at most {:.1f} mm apart on the tube", o.grid_step_px,
                           o.grid_step_px * scale, o.max_spacing_mm)},
      {"subset shape function", "affine (first order)"},
      {"matching criterion", "ZNSSD, inverse-compositional Gauss-Newton"},
      {"interpolant", "cubic B-spline"},
      {"correlation limits",
       fmt::format("ZNCC >= {:.2f}; residual <= {:g} x the images' noise; converged within {:g} px",
                   o.track.min_zncc, o.track.max_residual_ratio, o.track.max_update_px)},
      {"stereo correspondence",
       "the pair's left and right tracks, matched across at the reference"},
      {"stagger shift between the pairs",
       o.stagger_hold_mm > 0.
           ? fmt::format("each frame's estimate, held while it stays within {:.2f} mm of the "
                         "shift applied before (the rig unmoved)",
                         o.stagger_hold_mm)
           : std::string("each frame's own estimate")},
      {"reference",
       fmt::format("frame {}; moved to the last good frame when more than {:.0f} % of a "
                   "pair's points are lost; back at zero load (<= {:.0f} % of the "
                   "largest)",
                   reference_frame, 100. * o.update_lost_fraction,
                   100. * o.reanchor_load_fraction)},
      {"strain formulation", "Green-Lagrange, in the reference surface's hoop / axial basis"},
      {"strain calculation",
       fmt::format("local {} fit of the displacement over a circular window{}",
                   o.strain.quadratic ? "quadratic" : "linear",
                   o.strain.cubic_window_mm > 0.
                       ? fmt::format(", third order from {:.0f} mm", o.strain.cubic_window_mm)
                       : "")},
      {"strain window",
       fmt::format("radius {:.1f} mm (median of the points; {:.0f} mm asked, grown "
                   "up to {:.0f} mm where noisier)",
                   window_mm, o.strain.window_mm, o.strain.max_window_mm)},
      {"virtual strain gauge size", fmt::format("{:.1f} mm (window diameter + subset)", vsg)},
      {"spatial filtering",
       o.smoothing_window_mm > 0.
           ? fmt::format("subsets' smoothing of a curved displacement undone over {:.0f} mm",
                         o.smoothing_window_mm)
           : std::string("none")},
      {"temporal filtering", "none"},
      {"uncertainty", "per point, from the matching and the calibration's covariance"},
  };
  return t;
}

}  // namespace tubescope
