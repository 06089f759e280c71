#include "analysis/processing/record_processing.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <future>
#include <map>
#include <mutex>
#include <thread>

#include <fmt/core.h>

#include "analysis/cloud/cloud_io.h"
#include "analysis/processing/stagger_rig.h"
#include "analysis/results/result_store.h"
#include "analysis/stagger/learned_stagger.h"
#include "analysis/stagger/stagger_net.h"
#include "calibration/calibration_store.h"
#include "calibration/image_io.h"
#include "core/database/run_store.h"
#include "core/util/checksum.h"
#include "core/util/error.h"
#include "core/util/log.h"
#include "core/util/options_json.h"

namespace tubescope {
namespace fs = std::filesystem;

std::string MeshPath(int frame) { return fmt::format("meshes/{:06d}.ply", frame); }
std::string PairCloudPath(int frame, const std::string& pair) {
  return fmt::format("clouds/{:06d}_{}.pcd", frame, pair);
}

void ProcessOptions::Check(const Rig& rig) const {
  options::CheckWithin("pipeline", pipeline, rig);
  options::Expect(!first_frame || *first_frame >= 0, "first_frame", first_frame.value_or(0),
                  "a frame number >= 0");
  options::Expect(!first_frame || !last_frame || *last_frame >= *first_frame, "last_frame",
                  last_frame.value_or(0), "a frame number >= first_frame");
  options::ExpectInRange("jobs", jobs, 1, 1024);
  options::CheckWithin("fields", fields);
  for (const int f : frame_list) {
    options::Expect(f >= 0, "frame_list", f, "frame numbers >= 0");
  }
}

bool ProcessOptions::Selects(int frame) const {
  if ((first_frame && frame < *first_frame) || (last_frame && frame > *last_frame)) return false;
  return frame_list.empty() ||
         std::find(frame_list.begin(), frame_list.end(), frame) != frame_list.end();
}

void CheckProcessingInputs(const TestRecord& record, const ProcessOptions& o) {
  o.Check(record.rig());
  const fs::path cal_file = record.calibration_yaml_path();
  std::error_code ec;
  if (!fs::exists(cal_file, ec)) {
    throw Error(cal_file.string() + ": no calibration; run `tubescope calibrate " +
                record.root().string() + "` first");
  }
  if (o.pipeline.stagger_method != StaggerMode::kGeometric) {  // a bad model: one error, up front
    const fs::path model = StaggerModelPath(o.pipeline.stagger_model);
    StaggerNet::Shared(model);
    CheckStaggerModelCoversRig(model, record.rig(), Calibration::Load(cal_file));
  }
}

std::vector<FrameEntry> RegisterRecordFrames(const TestRecord& record, Database& db) {
  std::vector<FrameEntry> entries = record.Frames();
  if (entries.empty()) throw Error(record.index_csv().string() + ": no frames listed");
  std::vector<std::pair<int, double>> stamps;
  for (const FrameEntry& e : entries) stamps.emplace_back(e.frame, e.timestamp_s);
  RunStore(db).RegisterFrames(stamps);
  return entries;
}

std::string OptionsJson(const ProcessOptions& o) { return options::ToJson(o); }

ProcessOptions ProcessOptionsFromJson(const std::string& json) {
  nlohmann::json j = options::ParseJson(json);
  // "sigma" was the stagger-only weighting's name.
  if (const auto p = j.find("pipeline"); p != j.end() && p->is_object()) {
    if (const auto w = p->find("fit_weights"); w != p->end() && *w == "sigma") *w = "stagger";
  }
  ProcessOptions o = options::FromJsonValue<ProcessOptions>(j);
  // Keys added after runs were stored: a run without one used what came before it
  // (docs/decisions.md, "Stored options").
  const auto lacks = [&](const char* key) {
    return json.find(std::string("\"") + key + "\"") == std::string::npos;
  };
  if (lacks("mesher")) o.pipeline.mesher = Mesher::kPoisson;
  if (lacks("outlier")) o.pipeline.filter.outlier = OutlierTest::kSor;
  if (lacks("max_points_per_pair")) o.pipeline.stagger.max_points_per_pair = 100000000;
  if (lacks("matcher")) o.pipeline.stereo.matcher = Matcher::kSgbm;
  if (lacks("keep_height_curvature")) o.pipeline.height_field.keep_height_curvature = false;
  if (lacks("curvature_response")) o.pipeline.stereo.curvature_response = CurvatureModel::kUniform;
  if (lacks("fit_weights")) o.pipeline.fit_weights = FitWeights::kNone;
  if (lacks("covariance_cluster_slices")) o.pipeline.stagger.covariance_cluster_slices = 1;
  if (lacks("section_axis")) o.pipeline.section_axis = SectionAxis::kFrame;
  if (lacks("prefilter_sigma_px")) o.fields.track.prefilter_sigma_px = 0.;
  if (lacks("cubic_window_mm")) o.fields.strain.cubic_window_mm = 0.;
  if (lacks("max_spacing_mm")) o.fields.max_spacing_mm = 0.;
  if (lacks("sigma_target")) o.fields.strain.sigma_target = 0.;
  if (lacks("smoothing_window_mm")) o.fields.smoothing_window_mm = 0.;
  if (lacks("min_window_px")) o.fields.min_window_px = 0.;
  if (lacks("max_residual_ratio")) o.fields.track.max_residual_ratio = 0.;
  if (lacks("draw_stride")) o.pipeline.uncertainty.draw_stride = 1;
  if (lacks("widen_by_misfit")) o.fields.strain.widen_by_misfit = false;
  if (lacks("stagger_hold_mm")) o.fields.stagger_hold_mm = 0.;
  return o;
}

std::map<std::string, cv::Mat> LoadFrameImages(const TestRecord& record, const FrameEntry& e) {
  if (!e.missing.empty()) {
    std::string list;
    for (const std::string& c : e.missing) {
      list += (list.empty() ? "" : ", ") +
              fs::relative(record.frame_image(e.frame, c), record.root()).string();
    }
    throw Error("missing image(s): " + list);
  }
  // Decoded two at a time (PNG decoding is serial per image).
  std::map<std::string, std::future<cv::Mat>> decoding;
  std::size_t i = 0;
  for (const auto& [camera, file] : e.images) {
    decoding[camera] = std::async(i++ % 2 ? std::launch::async : std::launch::deferred,
                                  [file = file] { return ReadImage(file, cv::IMREAD_UNCHANGED); });
  }
  std::map<std::string, cv::Mat> images;
  for (auto& [camera, image] : decoding) {
    try {
      images[camera] = image.get();
    } catch (const InputError& bad) {
      throw Error("camera " + camera + ": cannot read " +
                  fs::relative(e.images.at(camera), record.root()).string() + ": " +
                  bad.what_was_wrong());
    }
  }
  return images;
}

namespace {

// The record's calibration, checked to exist (named in the error).
Calibration LoadRecordCalibration(const TestRecord& record, const ProcessOptions& o) {
  CheckProcessingInputs(record, o);
  return Calibration::Load(record.calibration_yaml_path());
}

// The calibrations row of the yaml in use (none when the file was put there by hand).
std::optional<std::int64_t> CalibrationId(const TestRecord& record, Database& db) {
  const fs::path cal_file = record.calibration_yaml_path();
  const auto row = CalibrationStore(db).CalibrationWithYaml(FileChecksum(cal_file));
  if (row) return row->id;
  log::Info(
      "{}: not written by `tubescope calibrate` here (no calibration with its checksum); "
      "frames.calibration_id stays empty",
      cal_file.string());
  return std::nullopt;
}

double SecondsSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

FrameRows ToFrameRows(int frame, std::int64_t run_id, std::optional<std::int64_t> cal_id,
                      const FrameResult& out) {
  FrameRows r;
  r.frame = frame;
  r.run_id = run_id;
  r.calibration_id = cal_id;
  r.measurements = FrameMeasurements(frame, out);
  for (const MethodResult* mo : {&out.corrected, &out.uncorrected}) {
    CylinderRow c;
    c.method = mo->method;
    for (int k = 0; k < 3; ++k) {
      c.axis[k] = mo->frame.y_world[k];
      c.origin[k] = mo->frame.origin_world[k];
    }
    c.radius_mm = mo->cylinder.radius_mm;
    c.rms_mm = mo->cylinder.rms_mm;
    c.points = static_cast<std::int64_t>(mo->cylinder.points_used);
    c.radius_sigma_mm = mo->radius_sigma_mm;
    r.cylinders.push_back(c);
  }
  for (const auto& [pair, st] : out.stagger) {
    Stagger row{pair,      out.reference_pair, st.shift.x(),  st.shift.z(),
                st.rms_mm, st.huber_cost_mm,   st.slices_used};
    if (const auto sigma = out.stagger_sigma.find(pair); sigma != out.stagger_sigma.end()) {
      row.sigma_px_mm = sigma->second.x(), row.sigma_pz_mm = sigma->second.y();
    }
    r.stagger.push_back(row);
  }
  for (const StaggerEstimate& e : out.stagger_estimates) {
    r.stagger_estimates.push_back(
        {e.pair, ToString(e.method), e.shift.x(), e.shift.z(), e.seconds});
  }
  r.timings = out.timings;
  return r;
}

}  // namespace

void RecordProcessor::SaveClouds(int frame, const FrameResult& out, FrameRows& r) const {
  const auto t = std::chrono::steady_clock::now();
  for (const auto& [pair, points] : out.filtered_clouds) {
    const std::string rel = PairCloudPath(frame, pair);
    CloudFile cloud;
    cloud.points = points;
    WriteCloudFile(record_.ResultPath(rel), cloud);
    r.artifacts.push_back({"cloud_" + pair, rel, static_cast<std::int64_t>(points.size()), 0});
  }
  r.timings.push_back({"save_clouds", SecondsSince(t)});
}

int RestFrame(const TestRecord& record) {
  const std::vector<FrameEntry> frames = record.Frames();
  return frames.empty() ? 0 : frames.front().frame;
}

RestAxisResult MeasureRestAxis(const TestRecord& record, const PreparedCalibration& calibration,
                               const PipelineOptions& pipeline) {
  RestAxisResult r;
  const std::vector<FrameEntry> frames = record.Frames();
  if (frames.empty()) {
    r.message = "the record's index lists no frame";
    return r;
  }
  r.frame = frames.front().frame;
  PipelineOptions o = pipeline;
  o.uncertainty.samples = 0;  // the corrected cylinder's axis alone
  try {
    const FrameResult out =
        ProcessFrame(LoadFrameImages(record, frames.front()), calibration, record.rig(), o);
    r.axis_world = out.corrected.frame.y_world;
    r.ok = true;
  } catch (const std::exception& ex) {
    r.message = ex.what();
  }
  return r;
}

RecordProcessor::RecordProcessor(const TestRecord& record, Database& db, std::int64_t run_id,
                                 const ProcessOptions& o)
    : record_(record),
      options_(o),
      calibration_(LoadRecordCalibration(record, o), record.rig(),
                   NeedsFloatMaps(o.pipeline.stereo)),
      calibration_id_(CalibrationId(record, db)),
      run_id_(run_id),
      results_(db) {
  if (o.save_mesh || o.save_clouds) record.PrepareResults();
}

std::optional<Eigen::Vector3d> RecordProcessor::RestAxisFor(const FrameEntry& e,
                                                            std::string& warning) {
  if (options_.pipeline.section_axis != SectionAxis::kRest) return std::nullopt;
  std::call_once(rest_frame_once_, [this] { rest_frame_ = RestFrame(record_); });
  if (rest_frame_ == e.frame) return std::nullopt;  // the axis at rest is this frame's own
  std::call_once(rest_once_,
                 [this] { rest_ = MeasureRestAxis(record_, calibration_, options_.pipeline); });
  if (rest_.ok) return rest_.axis_world;
  warning = fmt::format(
      "the specimen's axis at rest (frame {}'s) cannot be measured ({}): the sections are "
      "perpendicular to this frame's own fitted axis",
      rest_.frame, rest_.message);
  return std::nullopt;
}

FrameProcessResult RecordProcessor::Process(const FrameEntry& e,
                                            std::map<std::string, cv::Mat>* images_out) {
  FrameProcessResult a;
  a.frame = e.frame;
  try {
    const auto t0 = std::chrono::steady_clock::now();
    auto images = LoadFrameImages(record_, e);
    const double load_s = SecondsSince(t0);
    std::string rest_warning;
    const auto rest = RestAxisFor(e, rest_warning);
    FrameResult out = ProcessFrame(images, calibration_, record_.rig(), options_.pipeline, rest);
    if (images_out) *images_out = std::move(images);
    if (!rest_warning.empty()) out.warnings.push_back(rest_warning);
    out.timings.insert(out.timings.begin(), StageTiming{"load_images", load_s});
    FrameRows r = ToFrameRows(e.frame, run_id_, calibration_id_, out);
    if (options_.save_mesh && out.corrected.mesh.ok) {
      const auto t = std::chrono::steady_clock::now();
      const std::string rel = MeshPath(e.frame);
      SavePly(out.corrected.mesh.mesh, record_.ResultPath(rel),
              fmt::format("TubeScope frame {} corrected, specimen frame (mm), {} mesh, deviation = "
                          "radial deviation from the fitted cylinder r={:.3f} mm",
                          e.frame, ToString(options_.pipeline.mesher),
                          out.corrected.cylinder.radius_mm));
      r.artifacts.push_back({"mesh", rel,
                             static_cast<std::int64_t>(out.corrected.mesh.mesh.vertices.size()),
                             static_cast<std::int64_t>(out.corrected.mesh.mesh.faces.size())});
      r.timings.push_back({"save_mesh", SecondsSince(t)});
    }
    if (options_.save_clouds) SaveClouds(e.frame, out, r);
    r.timings.push_back({"frame_total", SecondsSince(t0)});
    a.warnings = out.warnings;
    if (r.measurements.empty()) throw Error("no section could be measured");
    if (out.corrected.mesh.ok) {
      a.mesh = std::make_shared<const TriangleMesh>(std::move(out.corrected.mesh.mesh));
    }
    std::lock_guard<std::mutex> lock(store_mutex_);
    results_.CommitFrame(r);
    a.result = std::move(r);
    a.ok = true;
  } catch (const StoreError&) {
    throw;  // the database itself is broken: stop
  } catch (const std::exception& ex) {
    a.message = ex.what();
    std::lock_guard<std::mutex> lock(store_mutex_);
    a.kept_earlier = results_.MarkFrameFailed(e.frame, run_id_, a.message);
    log::Warn("frame {}: failed: {}", e.frame, a.message);
  }
  return a;
}

ProcessSummary ProcessRecord(const TestRecord& record, Database& db, std::int64_t run_id,
                             const ProcessOptions& o, const ProgressCallback& progress,
                             StopFlag stop) {
  const auto start = std::chrono::steady_clock::now();
  RecordProcessor processor(record, db, run_id, o);
  ProcessSummary summary;
  RunStore runs(db);
  const std::vector<FrameEntry> entries = RegisterRecordFrames(record, db);

  std::vector<const FrameEntry*> todo;
  for (const FrameEntry& e : entries) {
    if (!o.Selects(e.frame)) continue;
    ++summary.frames_in_range;
    const auto row = runs.Frame(e.frame);
    if (row && row->status == FrameStatus::kDone && !o.force) {
      ++summary.skipped;
      continue;
    }
    todo.push_back(&e);
  }

  std::mutex mutex;  // summary, timings
  std::map<std::string, std::pair<double, int>> stage_sum;
  std::vector<std::string> stage_order;
  std::atomic<std::size_t> next{0}, done{0};
  auto worker = [&] {
    for (std::size_t i = next++; i < todo.size(); i = next++) {
      if (stop.Requested()) {
        std::lock_guard<std::mutex> lock(mutex);
        ++summary.not_started;
        continue;
      }
      const FrameProcessResult a = processor.Process(*todo[i]);
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (a.ok) {
          ++summary.processed;
          for (const StageTiming& t : a.result.timings) {
            if (!stage_sum.count(t.stage)) stage_order.push_back(t.stage);
            stage_sum[t.stage].first += t.seconds;
            stage_sum[t.stage].second += 1;
          }
        } else {
          summary.failures.emplace_back(
              a.frame, a.kept_earlier ? a.message + " (its earlier result is kept)" : a.message);
        }
        for (const std::string& w : a.warnings) {
          summary.warnings.push_back(fmt::format("frame {}: {}", a.frame, w));
        }
      }
      Report(progress, {"process", ++done, todo.size(),
                        fmt::format("frame {}{}", a.frame, a.ok ? "" : " FAILED")});
    }
  };
  const int jobs = std::max(1, std::min<int>(o.jobs, static_cast<int>(todo.size())));
  std::vector<std::thread> threads;
  std::exception_ptr error;
  std::mutex error_mutex;
  for (int j = 0; j < jobs; ++j) {
    threads.emplace_back([&] {
      try {
        worker();
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        next = todo.size();
      }
    });
  }
  for (std::thread& t : threads) t.join();
  if (error) std::rethrow_exception(error);
  std::sort(summary.failures.begin(), summary.failures.end());
  for (const std::string& stage : stage_order) {
    const auto& [sum, n] = stage_sum[stage];
    summary.mean_timings.push_back({stage, sum / n});
  }
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace tubescope
