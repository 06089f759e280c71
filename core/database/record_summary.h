// What `tubescope info` shows about a record: rig, calibration views, frames, database.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/database/database.h"
#include "core/record/test_record.h"

namespace tubescope {

struct PairSummary {
  std::string id, left, right;
  int views_complete = 0;    // both cameras' images present
  int views_incomplete = 0;  // one camera's image missing
};

struct RecordSummary {
  std::filesystem::path root;
  std::vector<PairSummary> pairs;
  std::vector<std::string> world_present, world_missing;  // camera ids
  int frames_indexed = 0;
  int frames_complete = 0;  // every camera's image present
  std::vector<int> frames_missing_images;
  std::vector<int> unindexed_frame_dirs;
  std::optional<int> laser_readings;  // nullopt: no reference/laser.csv
  bool calibration_yaml = false;      // results/calibration.yaml exists
  DatabaseStatus database;
};

// Reads only; never creates results/ or the database.
RecordSummary Summarize(const TestRecord& record);

}  // namespace tubescope
