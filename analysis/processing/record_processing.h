// `tubescope process`: every frame of a record through the per-frame pipeline, with the
// results committed to the store one frame at a time (one transaction each), so a killed run
// loses at most the frames in flight and the next run resumes. A frame that cannot be
// measured is marked failed with the reason and the others go on.
#pragma once

#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "analysis/fields/field_options.h"
#include "analysis/pipeline/frame_pipeline.h"
#include "analysis/results/result_store.h"
#include "core/database/database.h"
#include "core/record/measurement.h"
#include "core/record/test_record.h"
#include "core/util/progress.h"
#include "core/util/stop_flag.h"

namespace tubescope {

struct ProcessOptions {
  PipelineOptions pipeline;
  std::optional<int> first_frame, last_frame;  // inclusive range (--frames A:B)
  // Only these frames (and within the range); empty = every frame. A cluster task's chunk
  // (docs/cluster.md).
  std::vector<int> frame_list;
  int jobs = 2;           // frames at once (each frame also uses 2 threads); 2 measured best
  bool force = false;     // redo frames already done
  bool save_mesh = true;  // results/meshes/NNNNNN.ply (corrected, specimen frame)
  // results/clouds/NNNNNN_<pair>.pcd: each pair's filtered cloud (world frame), the training
  // data of `tubescope train-stagger`
  bool save_clouds = false;
  // The displacement and strain fields of every done frame, after the frames themselves
  // (analysis/processing/field_processing.h).
  FieldOptions fields;

  template <class Self, class Visit>
  static void Fields(Self& s, Visit& v) {
    v("pipeline", s.pipeline);
    v("fields", s.fields);
    v("first_frame", s.first_frame);
    v("last_frame", s.last_frame);
    v("frame_list", s.frame_list);
    v("jobs", s.jobs);
    v("force", s.force);
    v("save_mesh", s.save_mesh);
    v("save_clouds", s.save_clouds);
  }
  // Throws OptionError naming the option; called before anything is read or written.
  void Check(const Rig& rig) const;
  // Whether `frame` is one of those to process (the range and the list; done or not).
  bool Selects(int frame) const;
};

// What a run needs before its first frame, checked before anything is written: the options
// (OptionError), results/calibration.yaml (Error naming it) and, for the learned stagger, its
// model (one error naming the file). For `process`, the live path and `process --slurm`.
void CheckProcessingInputs(const TestRecord& record, const ProcessOptions& options);

// A frame's images by camera id, as stored (any depth); Error naming the missing or unreadable
// file.
std::map<std::string, cv::Mat> LoadFrameImages(const TestRecord& record, const FrameEntry& e);

// The record's frames from its index, registered in `db` (new ones pending); Error when the
// index lists none.
std::vector<FrameEntry> RegisterRecordFrames(const TestRecord& record, Database& db);

struct ProcessSummary {
  int frames_in_range = 0;
  int processed = 0;                                  // done in this run
  int skipped = 0;                                    // done before, left alone
  std::vector<std::pair<int, std::string>> failures;  // frame, reason (this run)
  std::vector<std::string> warnings;                  // "frame N: ..."
  double seconds = 0.;
  std::vector<StageTiming> mean_timings;  // per stage, over the frames processed
  int not_started = 0;                    // frames left pending because `stop` was set
  std::string field_report;               // the fields' lines (FieldReport), when made
};

// One frame's outcome (for the caller's summary and the live display).
struct FrameProcessResult {
  int frame = 0;
  bool ok = false;            // measured and committed
  std::string message;        // why not, when !ok
  bool kept_earlier = false;  // failed, and the frame's earlier result stays
  std::vector<std::string> warnings;
  FrameRows result;  // what was committed (measurements, stagger, cylinders, timings)
  // The corrected mesh in the specimen frame (also when not saved), for the live path's
  // bulge watch: no need to read back the PLY just written.
  std::shared_ptr<const TriangleMesh> mesh;
};

// The specimen's axis at rest: the corrected cylinder axis (world, unit) of the record's first
// frame in its index, measured from that frame's images with `pipeline` but no uncertainty
// draws. !ok with the reason when the frame cannot be read or measured.
struct RestAxisResult {
  int frame = 0;
  bool ok = false;
  std::string message;
  Eigen::Vector3d axis_world = Eigen::Vector3d::UnitY();
};
int RestFrame(const TestRecord& record);
RestAxisResult MeasureRestAxis(const TestRecord& record, const PreparedCalibration& calibration,
                               const PipelineOptions& pipeline);

// Processes single frames of one record into its store: the calibration is loaded, checked and
// its rectification maps prepared once, for `process` and for the live path (`monitor`).
// Process() is thread-safe (frames at once share the store under a mutex). With
// pipeline.section_axis = rest, every frame's sections are perpendicular to the specimen's axis
// at rest (MeasureRestAxis, once per processor), so that a run, a resumed run and a cluster
// task give the same digits; the first frame's own sections are in its own frame, which is
// that one.
class RecordProcessor {
 public:
  // Checks the options (OptionError) and loads the calibration (Error when there is none).
  RecordProcessor(const TestRecord& record, Database& db, std::int64_t run_id,
                  const ProcessOptions& options);
  RecordProcessor(const RecordProcessor&) = delete;
  RecordProcessor& operator=(const RecordProcessor&) = delete;

  // Load the images, measure, commit in one transaction (results, mesh file, timings); on
  // failure the frame is marked failed and an earlier result kept. Throws StoreError only.
  // With `images`, the decoded images are handed over there (for the frame's fields; left
  // empty when they could not be read).
  FrameProcessResult Process(const FrameEntry& entry,
                             std::map<std::string, cv::Mat>* images = nullptr);

 private:
  void SaveClouds(int frame, const FrameResult& out, FrameRows& r) const;
  // The axis at rest for a frame (empty for the first frame itself, with section_axis = frame,
  // or when the first frame cannot be measured: then `warning` says so).
  std::optional<Eigen::Vector3d> RestAxisFor(const FrameEntry& entry, std::string& warning);
  const TestRecord& record_;
  ProcessOptions options_;
  PreparedCalibration calibration_;
  std::optional<std::int64_t> calibration_id_;
  std::int64_t run_id_;
  ResultStore results_;
  std::mutex store_mutex_;
  std::once_flag rest_frame_once_, rest_once_;
  int rest_frame_ = 0;
  RestAxisResult rest_;
};

// Every option as JSON, stored with the run (provenance); ProcessOptionsFromJson reads it back
// (missing keys keep their defaults). Both from ProcessOptions::Fields.
std::string OptionsJson(const ProcessOptions& options);
ProcessOptions ProcessOptionsFromJson(const std::string& json);

// Throws OptionError for a bad option (before anything is written), Error when the record has
// no calibration (results/calibration.yaml) or index.
// `stop` (e.g. set by SIGTERM): the frames in flight are finished and committed, the others
// stay pending for the next run.
ProcessSummary ProcessRecord(const TestRecord& record, Database& db, std::int64_t run_id,
                             const ProcessOptions& options, const ProgressCallback& progress = {},
                             StopFlag stop = {});

// Relative paths (inside results/) of a frame's mesh and of a pair's filtered cloud.
std::string MeshPath(int frame);
std::string PairCloudPath(int frame, const std::string& pair);

}  // namespace tubescope
