#include "core/record/test_record.h"

#include <fmt/core.h>

#include <algorithm>
#include <charconv>
#include <set>

#include "core/util/csv.h"
#include "core/util/error.h"

namespace fs = std::filesystem;

namespace tubescope {
namespace {

bool ParseInt(std::string_view s, int* out) {
  if (s.empty()) return false;
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), *out);
  return ec == std::errc() && ptr == s.data() + s.size();
}

bool AllDigits(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

}  // namespace

TestRecord TestRecord::Open(const fs::path& root, const fs::path& results_dir) {
  std::error_code ec;
  if (!fs::is_directory(root, ec)) {
    throw InputError(root, "", "test record folder not found");
  }
  TestRecord r;
  r.root_ = fs::absolute(root).lexically_normal();
  if (r.root_.has_filename() == false) r.root_ = r.root_.parent_path();
  r.rig_ = Rig::Load(r.rig_path());
  r.results_overridden_ = !results_dir.empty();
  r.results_ =
      r.results_overridden_ ? fs::absolute(results_dir).lexically_normal() : r.root_ / "results";
  return r;
}

fs::path TestRecord::stereo_dir(const std::string& pair) const {
  return root_ / "calibration" / "stereo" / pair;
}

fs::path TestRecord::frame_dir(int frame) const {
  return frames_dir() / fmt::format("{:06d}", frame);
}

fs::path TestRecord::frame_image(int frame, const std::string& camera) const {
  return frame_dir(frame) / (camera + ".png");
}

fs::path TestRecord::ResultPath(const fs::path& relative) const {
  if (relative.is_absolute()) {
    throw Error("internal: result path '" + relative.string() + "' must be relative to results/");
  }
  for (const auto& part : relative) {
    if (part == "..") {
      throw Error("internal: result path '" + relative.string() + "' leaves results/");
    }
  }
  return results_ / relative;
}

void TestRecord::PrepareResults() const {
  std::error_code ec;
  if (!results_overridden_ && !fs::exists(results_, ec)) {
    const auto perms = fs::status(root_, ec).permissions();
    const auto write_bits =
        fs::perms::owner_write | fs::perms::group_write | fs::perms::others_write;
    if (!ec && (perms & write_bits) == fs::perms::none) {
      throw Error(root_.string() +
                  ": the record is read-only and has no results/ folder; "
                  "give a results folder elsewhere (--results DIR)");
    }
  }
  fs::create_directories(results_, ec);
  if (ec) throw Error(results_.string() + ": cannot create results folder: " + ec.message());
}

std::vector<StereoView> TestRecord::StereoViews(const std::string& pair,
                                                std::vector<fs::path>* ignored) const {
  const StereoPair* p = rig_.Pair(pair);
  if (!p) throw Error("rig has no stereo pair '" + pair + "' (" + rig_path().string() + ")");
  const std::string cams[2] = {rig_.cameras[p->left].id, rig_.cameras[p->right].id};
  std::map<int, StereoView> views;
  const fs::path dir = stereo_dir(pair);
  std::error_code ec;
  if (fs::is_directory(dir, ec)) {
    for (const auto& entry : fs::directory_iterator(dir)) {
      const fs::path& file = entry.path();
      const std::string name = file.filename().string();
      const std::string stem = file.stem().string();
      const auto underscore = stem.find('_');
      int index = -1;
      bool ok = entry.is_regular_file() && file.extension() == ".png" &&
                underscore != std::string::npos && AllDigits(stem.substr(0, underscore)) &&
                ParseInt(stem.substr(0, underscore), &index);
      const std::string cam = ok ? stem.substr(underscore + 1) : "";
      ok = ok && (cam == cams[0] || cam == cams[1]);
      if (!ok) {
        if (ignored) ignored->push_back(file);
        continue;
      }
      StereoView& v = views[index];
      v.index = index;
      v.images[cam] = file;
    }
  }
  std::vector<StereoView> out;
  for (auto& [index, v] : views) {
    for (const std::string& cam : cams) {
      if (!v.images.count(cam)) v.missing.push_back(cam);
    }
    out.push_back(std::move(v));
  }
  return out;
}

std::map<std::string, fs::path> TestRecord::WorldViews() const {
  std::map<std::string, fs::path> out;
  std::error_code ec;
  for (const Camera& c : rig_.cameras) {
    fs::path file = world_dir() / (c.id + ".png");
    if (fs::is_regular_file(file, ec)) out[c.id] = file;
  }
  return out;
}

std::vector<FrameEntry> TestRecord::Frames() const {
  const fs::path index = index_csv();
  std::error_code ec;
  if (!fs::is_regular_file(index, ec)) return {};
  CsvTable table = CsvTable::Read(index);
  const std::size_t frame_col = table.Column("frame");
  const std::size_t time_col = table.Column("timestamp_s");
  std::vector<FrameEntry> frames;
  std::map<int, int> seen;  // frame -> line
  for (const CsvTable::Row& row : table.rows()) {
    const long long frame = table.Integer(row, frame_col);
    if (frame < 0 || frame > 999999) {
      throw InputError(index, row.line,
                       "column 'frame': expected 0..999999, got " + std::to_string(frame));
    }
    if (auto it = seen.find(static_cast<int>(frame)); it != seen.end()) {
      throw InputError(index, row.line,
                       "frame " + std::to_string(frame) + " is listed twice (first on line " +
                           std::to_string(it->second) + ")");
    }
    seen[static_cast<int>(frame)] = row.line;
    FrameEntry e;
    e.frame = static_cast<int>(frame);
    e.timestamp_s = table.Number(row, time_col);
    e.line = row.line;
    e.dir = frame_dir(e.frame);
    for (const Camera& c : rig_.cameras) {
      fs::path file = frame_image(e.frame, c.id);
      if (fs::is_regular_file(file, ec)) {
        e.images[c.id] = file;
      } else {
        e.missing.push_back(c.id);
      }
    }
    frames.push_back(std::move(e));
  }
  std::sort(frames.begin(), frames.end(),
            [](const FrameEntry& a, const FrameEntry& b) { return a.frame < b.frame; });
  return frames;
}

std::vector<int> TestRecord::UnindexedFrameDirs() const {
  std::set<int> indexed;
  for (const FrameEntry& e : Frames()) indexed.insert(e.frame);
  std::vector<int> out;
  std::error_code ec;
  if (!fs::is_directory(frames_dir(), ec)) return out;
  for (const auto& entry : fs::directory_iterator(frames_dir())) {
    const std::string name = entry.path().filename().string();
    int frame = -1;
    if (entry.is_directory() && name.size() == 6 && AllDigits(name) && ParseInt(name, &frame) &&
        !indexed.count(frame)) {
      out.push_back(frame);
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<LaserReading> ReadDiameterCsv(const fs::path& file) {
  CsvTable table = CsvTable::Read(file);
  const std::size_t t = table.Column("timestamp_s");
  const std::size_t h = table.Column("height_mm");
  const std::size_t d = table.Column("diameter_mm");
  std::vector<LaserReading> out;
  for (const CsvTable::Row& row : table.rows()) {
    LaserReading r{table.Number(row, t), table.Number(row, h), table.Number(row, d), row.line};
    if (r.diameter_mm <= 0) {
      throw InputError(file, row.line, "column 'diameter_mm': expected a diameter > 0 mm");
    }
    out.push_back(r);
  }
  return out;
}

std::optional<std::vector<LaserReading>> TestRecord::LaserReadings() const {
  const fs::path file = laser_csv();
  std::error_code ec;
  if (!fs::exists(file, ec)) return std::nullopt;
  return ReadDiameterCsv(file);
}

}  // namespace tubescope
