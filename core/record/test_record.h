// A test record on disk (spec/test-record.md): paths, enumeration of calibration views and
// frames, parsing of frames/index.csv and reference/laser.csv. Inputs are read-only: the only
// place anything is written is results/ (or the folder given with a results override).
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/record/rig.h"

namespace tubescope {

// One board view of a stereo pair: calibration/stereo/<PAIR>/<NNN>_<CAM>.png.
struct StereoView {
  int index = 0;                                        // NNN
  std::map<std::string, std::filesystem::path> images;  // camera id -> file (present ones)
  std::vector<std::string> missing;                     // camera ids of the pair with no file
};

// A frame and its time (frames/index.csv's timestamp_s, the cameras' clock).
struct FrameTime {
  int frame = 0;
  double timestamp_s = 0.;
};

struct FrameEntry {
  int frame = 0;
  double timestamp_s = 0.;
  int line = 0;                                         // line in frames/index.csv
  std::filesystem::path dir;                            // frames/NNNNNN
  std::map<std::string, std::filesystem::path> images;  // camera id -> file (present ones)
  std::vector<std::string> missing;                     // camera ids with no image
};

struct LaserReading {
  double timestamp_s = 0.;
  double height_mm = 0.;
  double diameter_mm = 0.;
  int line = 0;
};

// Reads a CSV with the columns timestamp_s, height_mm, diameter_mm (reference/laser.csv, or a
// simulated record's truth diameters.csv; other columns ignored). Throws InputError with the
// line number on a malformed row.
std::vector<LaserReading> ReadDiameterCsv(const std::filesystem::path& file);

class TestRecord {
 public:
  // Opens a record folder and loads its rig.yaml (throws InputError if either is bad).
  // `results_dir` overrides <record>/results (for read-only records).
  static TestRecord Open(const std::filesystem::path& root,
                         const std::filesystem::path& results_dir = {});

  const std::filesystem::path& root() const { return root_; }
  const Rig& rig() const { return rig_; }

  std::filesystem::path rig_path() const { return root_ / "rig.yaml"; }
  std::filesystem::path stereo_dir(const std::string& pair) const;
  std::filesystem::path world_dir() const { return root_ / "calibration" / "world"; }
  std::filesystem::path frames_dir() const { return root_ / "frames"; }
  std::filesystem::path index_csv() const { return frames_dir() / "index.csv"; }
  std::filesystem::path laser_csv() const { return root_ / "reference" / "laser.csv"; }
  std::filesystem::path frame_dir(int frame) const;
  std::filesystem::path frame_image(int frame, const std::string& camera) const;

  // results/ and paths inside it. ResultPath rejects absolute paths and '..'.
  const std::filesystem::path& results_dir() const { return results_; }
  std::filesystem::path ResultPath(const std::filesystem::path& relative) const;
  std::filesystem::path database_path() const { return results_ / "tubescope.db"; }
  std::filesystem::path calibration_yaml_path() const { return results_ / "calibration.yaml"; }

  // Creates results/ if needed. Throws Error if the record is marked read-only (no write
  // permission bits on the record folder) and no results override was given: we honour the
  // marking even as root.
  void PrepareResults() const;

  // Board views of one pair, ordered by NNN. Files that do not follow the naming scheme or
  // name a camera outside the pair are listed in `ignored` (when given).
  std::vector<StereoView> StereoViews(const std::string& pair,
                                      std::vector<std::filesystem::path>* ignored = nullptr) const;
  // World board images: camera id -> file, for the cameras that have one.
  std::map<std::string, std::filesystem::path> WorldViews() const;
  // Frames listed in frames/index.csv (sorted by frame number) with their image files.
  // Throws InputError with the line number on a malformed index.
  std::vector<FrameEntry> Frames() const;
  // Frame folders on disk that index.csv does not list.
  std::vector<int> UnindexedFrameDirs() const;
  // reference/laser.csv if present; nullopt if the file does not exist.
  std::optional<std::vector<LaserReading>> LaserReadings() const;

 private:
  std::filesystem::path root_;
  std::filesystem::path results_;
  bool results_overridden_ = false;
  Rig rig_;
};

}  // namespace tubescope
