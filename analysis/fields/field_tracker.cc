#include "analysis/fields/field_tracker.h"

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <limits>
#include <optional>

#include <fmt/core.h>

#include "analysis/tracking/surface_strain.h"
#include "analysis/uncertainty/uncertainty.h"
#include "core/util/error.h"

namespace tubescope {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

const CameraCalibration& CameraOf(const Calibration& cal, const std::string& id) {
  const CameraCalibration* c = cal.Camera(id);
  if (!c) throw Error("camera " + id + ": not in the calibration");
  return *c;
}

// The frame's image of `camera` as one channel.
cv::Mat Gray(const std::map<std::string, cv::Mat>& images, const std::string& camera, int frame) {
  const auto it = images.find(camera);
  if (it == images.end() || it->second.empty()) {
    throw Error(fmt::format("camera {}: no image for frame {}", camera, frame));
  }
  if (it->second.channels() == 1) return it->second;
  cv::Mat gray;
  cv::cvtColor(it->second, gray, cv::COLOR_BGR2GRAY);
  return gray;
}

bool InBox(const Box& box, const Eigen::Vector3d& p) {
  if (!(box.max.array() > box.min.array()).all()) return true;  // no box given
  return (p.array() >= box.min.array()).all() && (p.array() <= box.max.array()).all();
}

// Whether the fitted cylinder at world point p faces `camera` within `max_deg`.
bool Faces(const CameraCalibration& camera, const FieldReference& ref, const Eigen::Vector3d& p,
           double max_deg) {
  const Eigen::Vector3d a = ref.cylinder.axis.normalized();
  Eigen::Vector3d n = p - ref.cylinder.point;
  n -= n.dot(a) * a;
  const Eigen::Vector3d v = (camera.T_world_cam.translation() - p).normalized();
  return n.normalized().dot(v) >= std::cos(max_deg * M_PI / 180.);
}

// The left camera's pixels per mm where the fitted cylinder is nearest to it: the focal
// length over that point's depth.
double PixelsPerMm(const CameraCalibration& cam, const CylinderFit& c) {
  const Eigen::Vector3d centre = cam.T_world_cam.translation();
  const Eigen::Vector3d a = c.axis.normalized();
  const Eigen::Vector3d foot = c.point + a * a.dot(centre - c.point);
  const Eigen::Vector3d nearest = foot + (centre - foot).normalized() * c.radius_mm;
  const double depth = (cam.T_world_cam.inverse() * nearest).z();
  return depth > 0. ? cam.K.at<double>(0, 0) / depth : 0.;
}

// The grid step (px): grid_step_px, or smaller where that would leave the points more than
// max_spacing_mm apart on the tube (a rig with fewer pixels per mm).
int GridStep(const CameraCalibration& left, const FieldReference& ref, const FieldOptions& o) {
  const double px_per_mm = PixelsPerMm(left, ref.cylinder);
  if (o.max_spacing_mm <= 0. || px_per_mm <= 0.) return o.grid_step_px;
  const int fit = static_cast<int>(std::floor(o.max_spacing_mm * px_per_mm));
  return std::clamp(fit, 2, o.grid_step_px);
}

// The left camera's subset centres on the tube: every GridStep px where the subset's centre
// and corners meet the fitted cylinder inside the specimen's box and above the base plane, and
// the surface there faces both cameras within max_incidence_deg.
std::vector<cv::Point> PairGrid(const CameraCalibration& left, const CameraCalibration& right,
                                const FieldReference& ref, const Rig& rig, cv::Size size,
                                const FieldOptions& o) {
  const int r = o.track.subset_radius, step = GridStep(left, ref, o);
  const double top = rig.specimen.height_mm.value_or(std::numeric_limits<double>::infinity());
  auto on_tube = [&](double x, double y) -> std::optional<Eigen::Vector3d> {
    const auto p = PixelHitsCylinder(left, {x, y}, ref.cylinder.point, ref.cylinder.axis,
                                     ref.cylinder.radius_mm);
    if (!p || !InBox(rig.specimen.roi_world, *p)) return std::nullopt;
    const double h = ref.specimen.Height(*p);
    if (h < 0. || h > top) return std::nullopt;
    return p;
  };
  std::vector<cv::Point> out;
  for (int y = r + 1; y < size.height - r - 1; y += step) {
    for (int x = r + 1; x < size.width - r - 1; x += step) {
      const auto p = on_tube(x, y);
      if (!p || !Faces(left, ref, *p, o.max_incidence_deg) ||
          !Faces(right, ref, *p, o.max_incidence_deg)) {
        continue;
      }
      if (!on_tube(x - r, y - r) || !on_tube(x + r, y - r) || !on_tube(x - r, y + r) ||
          !on_tube(x + r, y + r)) {
        continue;
      }
      out.emplace_back(x, y);
    }
  }
  return out;
}

// The covariance (world, mm^2) of a triangulated point from its two matches' sigmas.
Eigen::Matrix3d PositionCovariance(const CameraCalibration& l, const CameraCalibration& r,
                                   const Eigen::Vector2d& lp, const Eigen::Vector2d& rp,
                                   const TrackedPoint& tl, const TrackedPoint& tr,
                                   const Eigen::Vector3d& p) {
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  const Eigen::Vector2d steps[4] = {
      {tl.sigma_u_px, 0.}, {0., tl.sigma_v_px}, {tr.sigma_u_px, 0.}, {0., tr.sigma_v_px}};
  for (int k = 0; k < 4; ++k) {
    if (steps[k].squaredNorm() == 0.) continue;
    const auto q = k < 2 ? TriangulatePixels(l, r, lp + steps[k], rp)
                         : TriangulatePixels(l, r, lp, rp + steps[k]);
    if (!q) continue;
    const Eigen::Vector3d d = q->world - p;
    cov += d * d.transpose();
  }
  return cov;
}

double Sd(const Eigen::Matrix3d& cov, const Eigen::Vector3d& dir) {
  return std::sqrt(std::max(0., dir.dot(cov * dir)));
}

}  // namespace

FieldReference MakeFieldReference(int frame, const CylinderRow& c, const Rig& rig) {
  FieldReference ref;
  ref.frame = frame;
  ref.cylinder.ok = true;
  ref.cylinder.axis = Eigen::Vector3d(c.axis[0], c.axis[1], c.axis[2]).normalized();
  ref.cylinder.point = Eigen::Vector3d(c.origin[0], c.origin[1], c.origin[2]);
  ref.cylinder.radius_mm = c.radius_mm;
  ref.specimen = MakeSpecimenFrame(ref.cylinder, rig.specimen, rig.lasers);
  return ref;
}

struct FieldTracker::PairTracks {
  int pair_index = 0;
  std::string id;
  CameraCalibration left, right;
  std::unique_ptr<StereoTracks> tracks;
  int first_id = 0;
  // The previous call's frame, its images and which points it placed (for a reference update).
  int last_frame = -1;
  cv::Mat last_left, last_right;
  std::vector<char> last_world;
  std::vector<std::optional<Eigen::Vector3d>> ref_pos;    // specimen frame of the reference
  std::vector<std::optional<Eigen::Vector3d>> ref_world;  // world, before the stagger shift
  std::vector<Eigen::Matrix3d> ref_cov;                   // specimen frame of the reference
  std::vector<Eigen::Matrix3d> cov;                       // the last frame's
  std::vector<Eigen::Matrix3d> cal_cov;  // its displacement's calibration part (specimen)
};

FieldTracker::~FieldTracker() = default;

FieldTracker::FieldTracker(const Calibration& calibration, const Rig& rig,
                           const FieldReference& reference,
                           const std::map<std::string, cv::Mat>& images, const PairShifts& shifts,
                           const FieldOptions& options)
    : options_(options), reference_(reference) {
  options_.Check();
  int next_id = 0;
  for (std::size_t k = 0; k < rig.pairs.size(); ++k) {
    const StereoPair& pair = rig.pairs[k];
    auto t = std::make_unique<PairTracks>();
    t->pair_index = static_cast<int>(k);
    t->id = pair.id;
    t->left = CameraOf(calibration, rig.cameras.at(pair.left).id);
    t->right = CameraOf(calibration, rig.cameras.at(pair.right).id);
    const double scale = PixelsPerMm(t->left, reference.cylinder);
    if (scale > 0. && (px_per_mm_ <= 0. || scale < px_per_mm_)) px_per_mm_ = scale;
    const cv::Mat left = Gray(images, t->left.id, reference.frame);
    std::vector<cv::Point> centres =
        PairGrid(t->left, t->right, reference, rig, left.size(), options_);
    if (centres.empty()) continue;
    std::vector<SubsetWarp> start =
        RightStartsFromCylinder(t->left, t->right, centres, reference.cylinder.point,
                                reference.cylinder.axis, reference.cylinder.radius_mm);
    t->first_id = next_id;
    next_id += static_cast<int>(centres.size());
    t->tracks = std::make_unique<StereoTracks>(left, Gray(images, t->right.id, reference.frame),
                                               std::move(centres), start, t->left, t->right,
                                               options_.track, options_.search_px, reference.frame);
    pairs_.push_back(std::move(t));
  }
  if (pairs_.empty()) {
    throw Error(
        fmt::format("frame {}: no material point to follow (the fitted cylinder faces no "
                    "pair's cameras within {} degrees inside the specimen's box)",
                    reference.frame, options_.max_incidence_deg));
  }
  options_ = options_.ForImageScale(px_per_mm_);
  sampler_ = std::make_unique<CalibrationSampler>(calibration, rig);
  reference_field_ = Track(reference.frame, images, shifts, true, false);
}

FrameField FieldTracker::Next(int frame, const std::map<std::string, cv::Mat>& images,
                              const PairShifts& shifts, bool zero_load) {
  return Track(frame, images, shifts, false, zero_load);
}

void FieldTracker::DrawCalibrations(int samples, std::uint64_t seed) {
  calibration_samples_ = samples;
  calibration_seed_ = seed;
}

void FieldTracker::CalibrationPart(int frame, const std::vector<StereoTrackFrame>& frames) {
  for (const auto& pair : pairs_)
    pair->cal_cov.assign(pair->ref_pos.size(), Eigen::Matrix3d::Zero());
  if (calibration_samples_ < 2 || sampler_->pairs().empty()) return;
  std::map<std::string, PlacePairs> places;
  std::map<std::string, std::vector<std::size_t>> which;
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    const PairTracks& pair = *pairs_[k];
    const auto& world = frames[k].world;
    for (std::size_t i = 0; i < world.size() && i < pair.ref_world.size(); ++i) {
      if (!world[i] || !pair.ref_world[i]) continue;
      places[pair.id].reference.push_back(*pair.ref_world[i]);
      places[pair.id].current.push_back(*world[i]);
      which[pair.id].push_back(i);
    }
  }
  const auto cov = DisplacementCovariances(*sampler_, places, calibration_samples_,
                                           calibration_seed_ + static_cast<std::uint64_t>(frame));
  const Eigen::Matrix3d R = reference_.specimen.T_specimen_world.linear();
  for (const auto& pair : pairs_) {
    const auto it = cov.find(pair->id);
    if (it == cov.end()) continue;
    const std::vector<std::size_t>& index = which[pair->id];
    for (std::size_t j = 0; j < index.size(); ++j)
      pair->cal_cov[index[j]] = R * it->second[j] * R.transpose();
  }
}

void FieldTracker::Resume(const FrameField& previous, const ImagesOf& images_of) {
  if (previous.points.size() != size()) {
    throw Error(
        fmt::format("frame {}: its stored field has {} points, the reference frame {} "
                    "gives {}",
                    previous.frame, previous.points.size(), reference_.frame, size()));
  }
  for (const auto& pair : pairs_) ResumePair(*pair, previous, images_of);
  reference_updates_ = previous.reference_updates;
  reanchors_ = previous.reanchors;
}

namespace {

// The reference frame of `camera`'s chain in a stored field (the field's reference when the
// camera is not listed).
int ChainFrame(const FrameField& field, const std::string& camera) {
  for (const CameraFieldStats& c : field.cameras) {
    if (c.camera == camera) return c.reference_frame;
  }
  return field.reference_frame;
}

// A camera's chain, seeds and last sigmas from the stored links of points [first, first + n).
struct StoredCamera {
  TrackChain chain;
  std::vector<SubsetWarp> seeds;
  std::vector<Eigen::Vector2d> sigma;
};
StoredCamera FromLinks(const FrameField& field, std::size_t first, std::size_t n, bool left,
                       int chain_frame) {
  StoredCamera out;
  out.chain.reference_frame = chain_frame;
  for (std::size_t i = 0; i < n; ++i) {
    const FieldPoint& p = field.points[first + i];
    const TrackLink& l = left ? p.link_left : p.link_right;
    out.chain.anchors.emplace_back(l.anchor_x_px, l.anchor_y_px);
    out.chain.sigma_px.emplace_back(l.chain_sigma_u_px, l.chain_sigma_v_px);
    out.seeds.push_back(left ? p.seed_left : p.seed_right);
    // A file without links: a camera that matched the point has its (unknown) sigma as zero.
    const bool matched = std::isfinite(left ? p.zncc_left : p.zncc_right);
    const Eigen::Vector2d sigma(l.sigma_u_px, l.sigma_v_px);
    out.sigma.push_back(sigma.allFinite() || !matched ? sigma : Eigen::Vector2d::Zero());
  }
  return out;
}

}  // namespace

void FieldTracker::ResumePair(PairTracks& pair, const FrameField& previous,
                              const ImagesOf& images_of) {
  const std::size_t first = static_cast<std::size_t>(pair.first_id);
  const std::size_t n = pair.tracks->reference().size();
  pair.tracks->ResetToOrigin();
  const int left_frame = ChainFrame(previous, pair.left.id);
  const int right_frame = ChainFrame(previous, pair.right.id);
  StoredCamera l = FromLinks(previous, first, n, true, left_frame);
  StoredCamera r = FromLinks(previous, first, n, false, right_frame);
  if (right_frame != left_frame) {
    throw Error(
        fmt::format("frame {}: pair {}'s cameras track against different frames ({} and "
                    "{})",
                    previous.frame, pair.id, left_frame, right_frame));
  }
  if (left_frame != reference_.frame) {
    const std::map<std::string, cv::Mat> chained = images_of(left_frame);
    pair.tracks->left().SetChain(Gray(chained, pair.left.id, left_frame), std::move(l.chain));
    pair.tracks->right().SetChain(Gray(chained, pair.right.id, right_frame), std::move(r.chain));
  }
  pair.tracks->left().set_seeds(std::move(l.seeds));
  pair.tracks->right().set_seeds(std::move(r.seeds));
  pair.tracks->left().set_last_sigma_px(std::move(l.sigma));
  pair.tracks->right().set_last_sigma_px(std::move(r.sigma));
  pair.last_world.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) pair.last_world[i] = previous.points[first + i].followed();
  pair.last_frame = previous.frame;
  pair.last_left = pair.last_right = cv::Mat();
  // No update to the reference itself, nor when updates are off.
  if (previous.frame == reference_.frame || options_.update_lost_fraction >= 1.) return;
  const std::map<std::string, cv::Mat> last = images_of(previous.frame);
  pair.last_left = Gray(last, pair.left.id, previous.frame).clone();
  pair.last_right = Gray(last, pair.right.id, previous.frame).clone();
}

namespace {

CameraFieldStats Stats(const std::string& camera, const CameraTrackFrame& f,
                       const CameraTracks& tracks) {
  return {camera, f.tracked, f.lost, f.median_zncc, tracks.chain().reference_frame};
}

TrackLink Link(const CameraTracks& tracks, std::size_t i) {
  TrackLink l;
  l.anchor_x_px = tracks.chain().anchors[i].x();
  l.anchor_y_px = tracks.chain().anchors[i].y();
  l.chain_sigma_u_px = tracks.chain().sigma_px[i].x();
  l.chain_sigma_v_px = tracks.chain().sigma_px[i].y();
  l.sigma_u_px = tracks.last_sigma_px()[i].x();
  l.sigma_v_px = tracks.last_sigma_px()[i].y();
  return l;
}

// Whether more than `fraction` of the points placed in the previous frame are not in `now`,
// not counting those whose pattern changed (a moved reference would carry the change's texture
// into them as error).
bool TooManyLost(const std::vector<char>& before, const StereoTrackFrame& now, double fraction) {
  int had = 0, lost = 0;
  for (std::size_t i = 0; i < before.size() && i < now.world.size(); ++i) {
    if (!before[i]) continue;
    ++had;
    const bool changed = now.left.points[i].status == TrackStatus::kChanged ||
                         now.right.points[i].status == TrackStatus::kChanged;
    if (!now.world[i] && !changed) ++lost;
  }
  return had > 0 && lost > fraction * had;
}

double Zncc(const TrackedPoint& p) { return p.ok() ? p.zncc : kNaN; }

}  // namespace

StereoTrackFrame FieldTracker::Follow(PairTracks& pair, int frame, const cv::Mat& left,
                                      const cv::Mat& right, bool reference, bool zero_load) {
  const bool updates = options_.update_lost_fraction < 1.;
  const bool can_update =
      updates && !reference && !pair.last_left.empty() && pair.last_frame != reference_.frame;
  // The state before this frame, kept only where an update may be tried from it.
  std::optional<StereoTracks> prior;
  if (can_update) prior = *pair.tracks;
  StereoTrackFrame st = pair.tracks->Next(frame, left, right);
  if (!reference && zero_load && options_.reanchor_load_fraction > 0. &&
      !pair.tracks->at_origin()) {
    if (pair.tracks->Reanchor(frame, left, right, st)) ++reanchors_;
  } else if (can_update && TooManyLost(pair.last_world, st, options_.update_lost_fraction)) {
    StereoTracks trial = std::move(*prior);
    trial.Rebase(pair.last_left, pair.last_right, pair.last_frame);
    StereoTrackFrame moved = trial.Next(frame, left, right);
    if (moved.tracked > st.tracked) {
      *pair.tracks = std::move(trial);
      st = std::move(moved);
      ++reference_updates_;
    }
  }
  pair.last_frame = frame;
  pair.last_left = updates ? left.clone() : cv::Mat();
  pair.last_right = updates ? right.clone() : cv::Mat();
  pair.last_world.assign(st.world.size(), 0);
  for (std::size_t i = 0; i < st.world.size(); ++i) {
    pair.last_world[i] = st.world[i] && (reference || (i < pair.ref_pos.size() && pair.ref_pos[i]));
  }
  return st;
}

FrameField FieldTracker::Track(int frame, const std::map<std::string, cv::Mat>& images,
                               const PairShifts& shifts, bool reference, bool zero_load) {
  FrameField field;
  field.frame = frame;
  field.reference_frame = reference_.frame;
  const Eigen::Matrix3d R = reference_.specimen.T_specimen_world.linear();
  std::vector<StereoTrackFrame> frames;
  frames.reserve(pairs_.size());
  for (const auto& pair : pairs_) {
    frames.push_back(Follow(*pair, frame, Gray(images, pair->left.id, frame),
                            Gray(images, pair->right.id, frame), reference, zero_load));
    const StereoTrackFrame& st = frames.back();
    field.cameras.push_back(Stats(pair->left.id, st.left, pair->tracks->left()));
    field.cameras.push_back(Stats(pair->right.id, st.right, pair->tracks->right()));
    Eigen::Vector3d shift = Eigen::Vector3d::Zero();
    if (const auto it = shifts.find(pair->id); it != shifts.end()) {
      shift = {it->second.x(), 0., it->second.y()};
    }
    const std::size_t n = st.world.size();
    if (reference) {
      pair->ref_pos.assign(n, std::nullopt);
      pair->ref_world.assign(st.world.begin(), st.world.end());
      pair->ref_cov.assign(n, Eigen::Matrix3d::Zero());
    }
    pair->cov.assign(n, Eigen::Matrix3d::Zero());
    const ReferenceSubsets& subsets = pair->tracks->reference();
    for (std::size_t i = 0; i < n; ++i) {
      FieldPoint p;
      p.id = pair->first_id + static_cast<int>(i);
      p.pair = pair->pair_index;
      p.left_x_px = subsets.centre(i).x;
      p.left_y_px = subsets.centre(i).y;
      p.seed_left = pair->tracks->left().seeds()[i];
      p.seed_right = pair->tracks->right().seeds()[i];
      p.link_left = Link(pair->tracks->left(), i);
      p.link_right = Link(pair->tracks->right(), i);
      const TrackedPoint& tl = st.left.points[i];
      const TrackedPoint& tr = st.right.points[i];
      p.zncc_left = Zncc(tl);
      p.zncc_right = Zncc(tr);
      std::optional<Eigen::Vector3d> now;
      if (st.world[i]) {
        now = reference_.specimen.ToSpecimen(*st.world[i] + shift);
        pair->cov[i] = R *
                       PositionCovariance(pair->left, pair->right, st.left_px[i], st.right_px[i],
                                          tl, tr, *st.world[i]) *
                       R.transpose();
        if (reference) {
          pair->ref_pos[i] = now;
          pair->ref_cov[i] = pair->cov[i];
        }
      }
      const auto& ref = pair->ref_pos[i];
      p.x_ref = ref ? ref->x() : kNaN;
      p.y_ref = ref ? ref->y() : kNaN;
      p.z_ref = ref ? ref->z() : kNaN;
      const bool followed = ref && now;
      p.x = followed ? now->x() : kNaN;
      p.y = followed ? now->y() : kNaN;
      p.z = followed ? now->z() : kNaN;
      field.points.push_back(p);
    }
  }
  field.reference_updates = reference_updates_;
  field.reanchors = reanchors_;
  CalibrationPart(frame, frames);
  Measure(field);
  return field;
}

namespace {

// Each followed point's place moved by the shift undoing its subsets' smoothing of a curved
// displacement (SubsetSmoothingShifts; nothing with FieldOptions::smoothing_window_mm 0).
void UndoSubsetSmoothing(FrameField& field, const FieldOptions& o) {
  if (o.smoothing_window_mm <= 0.) return;
  const std::size_t n = field.points.size();
  std::vector<std::optional<Eigen::Vector3d>> ref(n), now(n);
  std::vector<Eigen::Vector2d> px(n);
  std::vector<int> group(n);
  for (std::size_t k = 0; k < n; ++k) {
    const FieldPoint& p = field.points[k];
    group[k] = p.pair;
    px[k] = {p.left_x_px, p.left_y_px};
    if (!std::isfinite(p.x_ref) || !p.followed()) continue;
    ref[k] = Eigen::Vector3d(p.x_ref, p.y_ref, p.z_ref);
    now[k] = Eigen::Vector3d(p.x, p.y, p.z);
  }
  // A square subset's second moment per axis, the prefilter's own added.
  const double side = 2. * o.track.subset_radius + 1.;
  const double variance =
      (side * side - 1.) / 12. + o.track.prefilter_sigma_px * o.track.prefilter_sigma_px;
  const std::vector<Eigen::Vector3d> shift =
      SubsetSmoothingShifts(ref, now, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY(), px,
                            variance, o.smoothing_window_mm, group);
  for (std::size_t k = 0; k < n; ++k) {
    FieldPoint& p = field.points[k];
    if (!now[k]) continue;
    p.x += shift[k].x();
    p.y += shift[k].y();
    p.z += shift[k].z();
  }
}

}  // namespace

void FieldTracker::Measure(FrameField& field) const {
  const std::size_t n = field.points.size();
  UndoSubsetSmoothing(field, options_);
  std::vector<std::optional<Eigen::Vector3d>> ref(n), now(n);
  std::vector<Eigen::Vector2d> sigma_ta(n, Eigen::Vector2d::Zero());
  const Eigen::Vector3d a = Eigen::Vector3d::UnitY();
  for (const auto& pair : pairs_) {
    for (std::size_t i = 0; i < pair->cov.size(); ++i) {
      const std::size_t k = static_cast<std::size_t>(pair->first_id) + i;
      FieldPoint& p = field.points[k];
      p.angle_deg = p.u_radial_mm = p.u_tangential_mm = p.u_axial_mm = kNaN;
      p.sigma_u_radial_mm = p.sigma_u_tangential_mm = p.sigma_u_axial_mm = kNaN;
      if (!std::isfinite(p.x_ref)) continue;
      ref[k] = Eigen::Vector3d(p.x_ref, p.y_ref, p.z_ref);
      double angle = std::atan2(p.z_ref, p.x_ref) * 180. / M_PI;
      p.angle_deg = angle < 0. ? angle + 360. : angle;
      const Eigen::Vector3d radial = Eigen::Vector3d(p.x_ref, 0., p.z_ref).normalized();
      const Eigen::Vector3d hoop = radial.cross(a);
      // The matching part, independent between points, for the strain; the calibration's too
      // for the displacement.
      const Eigen::Matrix3d cov = pair->cov[i] + pair->ref_cov[i];
      sigma_ta[k] = {Sd(cov, hoop), Sd(cov, a)};
      const Eigen::Matrix3d all = cov + pair->cal_cov[i];
      p.sigma_u_radial_mm = Sd(all, radial);
      p.sigma_u_tangential_mm = Sd(all, hoop);
      p.sigma_u_axial_mm = Sd(all, a);
      if (!p.followed()) continue;
      now[k] = Eigen::Vector3d(p.x, p.y, p.z);
      const Eigen::Vector3d d = *now[k] - *ref[k];
      p.u_radial_mm = d.dot(radial);
      p.u_tangential_mm = d.dot(hoop);
      p.u_axial_mm = d.dot(a);
    }
  }
  std::vector<int> group(n);
  for (std::size_t k = 0; k < n; ++k) group[k] = field.points[k].pair;
  const std::vector<PointStrain> strains =
      SurfaceStrains(ref, now, Eigen::Vector3d::Zero(), a, options_.strain, sigma_ta, group);
  for (std::size_t k = 0; k < n; ++k) {
    FieldPoint& p = field.points[k];
    const PointStrain& s = strains[k];
    const double v = s.ok ? 1. : kNaN;  // NaN propagates to every strain column
    p.e_hoop = v * s.e_hoop;
    p.e_axial = v * s.e_axial;
    p.e_shear = v * s.e_shear;
    p.e1 = v * s.e1;
    p.e2 = v * s.e2;
    p.e_angle_deg = v * s.angle_rad * 180. / M_PI;
    p.e_hoop_engineering = v * (std::sqrt(1. + 2. * s.e_hoop) - 1.);
    p.sigma_e_hoop = v * s.sigma_e_hoop;
    p.sigma_e_axial = v * s.sigma_e_axial;
    p.sigma_e_shear = v * s.sigma_e_shear;
    p.sigma_e1 = v * s.sigma_e1;
    p.sigma_e2 = v * s.sigma_e2;
    p.strain_window_mm = v * s.window_mm;
  }
}

}  // namespace tubescope
