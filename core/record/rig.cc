#include "core/record/rig.h"

#include <fmt/core.h>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <set>

#include "core/util/error.h"
#include "core/util/yaml_check.h"

namespace tubescope {

std::string ToString(Side side) { return side == Side::kLeft ? "left" : "right"; }

namespace {

// Reads typed values from FileStorage nodes, throwing InputError with the key path.
class Reader {
 public:
  explicit Reader(std::filesystem::path file) : file_(std::move(file)) {}

  [[noreturn]] void Fail(const std::string& key, const std::string& what) const {
    throw InputError(file_, key, what);
  }

  cv::FileNode Required(const cv::FileNode& parent, const std::string& name,
                        const std::string& key) const {
    cv::FileNode n = Optional(parent, name, key);
    if (n.empty() || n.isNone()) Fail(key, "missing (required)");
    return n;
  }

  // parent[name], empty when absent; fails naming the parent when it is not a map (OpenCV
  // would assert).
  cv::FileNode Optional(const cv::FileNode& parent, const std::string& name,
                        const std::string& key) const {
    if (!parent.isMap()) {
      const std::string parent_key =
          key.size() > name.size() ? key.substr(0, key.size() - name.size() - 1) : "";
      Fail(parent_key, "expected a map (with " + name + ")");
    }
    return parent[name];
  }

  double Number(const cv::FileNode& n, const std::string& key) const {
    if (!n.isReal() && !n.isInt()) Fail(key, "expected a number");
    double v = static_cast<double>(n);
    if (!std::isfinite(v)) Fail(key, "expected a finite number");
    return v;
  }

  int Integer(const cv::FileNode& n, const std::string& key) const {
    if (!n.isInt()) Fail(key, "expected an integer");
    return static_cast<int>(n);
  }

  std::string String(const cv::FileNode& n, const std::string& key) const {
    if (n.isString()) return static_cast<std::string>(n);
    if (n.isInt()) return std::to_string(static_cast<int>(n));
    Fail(key, "expected a string");
  }

  Eigen::Vector3d Vector3(const cv::FileNode& n, const std::string& key) const {
    if (!n.isSeq() || n.size() != 3) Fail(key, "expected a list of 3 numbers [x, y, z]");
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) v[i] = Number(n[i], key + "[" + std::to_string(i) + "]");
    return v;
  }

  Eigen::Vector3d UnitVector(const cv::FileNode& n, const std::string& key) const {
    Eigen::Vector3d v = Vector3(n, key);
    if (v.norm() < 1e-9) Fail(key, "expected a non-zero direction vector, got [0, 0, 0]");
    return v.normalized();
  }

  Board ParseBoard(const cv::FileNode& n, const std::string& key) const {
    if (!n.isMap()) Fail(key, "expected a map with type, cols, rows, square_mm");
    Board b;
    std::string type = String(Required(n, "type", key + ".type"), key + ".type");
    const auto names = Names(BoardType{});
    const auto named = std::find_if(names.begin(), names.end(),
                                    [&](const auto& entry) { return entry.name == type; });
    if (named == names.end()) {
      Fail(key + ".type",
           "expected 'chessboard', 'circles_asymmetric' or 'dual_circles', got '" + type + "'");
    }
    b.type = named->value;
    b.cols = Integer(Required(n, "cols", key + ".cols"), key + ".cols");
    b.rows = Integer(Required(n, "rows", key + ".rows"), key + ".rows");
    b.square_mm = Number(Required(n, "square_mm", key + ".square_mm"), key + ".square_mm");
    if (b.cols <= 0) Fail(key + ".cols", "expected an integer > 0, got " + std::to_string(b.cols));
    if (b.rows <= 0) Fail(key + ".rows", "expected an integer > 0, got " + std::to_string(b.rows));
    if (b.square_mm <= 0) Fail(key + ".square_mm", "expected a size > 0 mm");
    if (!Optional(n, "gap_mm", key + ".gap_mm").empty()) {
      b.gap_mm = Number(n["gap_mm"], key + ".gap_mm");
      if (b.gap_mm < 0) Fail(key + ".gap_mm", "expected a distance >= 0 mm");
    }
    if (!Optional(n, "circle_diameter_mm", key + ".circle_diameter_mm").empty()) {
      b.circle_diameter_mm = Number(n["circle_diameter_mm"], key + ".circle_diameter_mm");
      if (b.type == BoardType::kChessboard) {
        Fail(key + ".circle_diameter_mm", "a chessboard has no circles; remove the key");
      }
      // Neighbouring centres of an asymmetric grid are sqrt(2) square_mm apart.
      if (!(b.circle_diameter_mm > 0. && b.circle_diameter_mm < std::sqrt(2.) * b.square_mm)) {
        Fail(key + ".circle_diameter_mm",
             "expected a diameter > 0 mm and below the circles' spacing (sqrt(2) x square_mm = " +
                 std::to_string(std::sqrt(2.) * b.square_mm) + " mm)");
      }
    }
    if (b.type == BoardType::kChessboard && (b.cols < 2 || b.rows < 2)) {
      Fail(key, "a chessboard needs at least 2x2 inner corners");
    }
    return b;
  }

 private:
  std::filesystem::path file_;
};

std::vector<StereoPair> DerivePairs(const std::vector<Camera>& cameras,
                                    const std::filesystem::path& file) {
  auto fail = [&](const std::string& key, const std::string& what) {
    throw InputError(file, key, what);
  };
  // Pairs in order of first appearance; each with exactly one left and one right camera.
  std::vector<StereoPair> derived;
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    const Camera& c = cameras[i];
    auto it = std::find_if(derived.begin(), derived.end(),
                           [&](const StereoPair& p) { return p.id == c.pair; });
    if (it == derived.end()) {
      derived.push_back(StereoPair{c.pair, -1, -1});
      it = derived.end() - 1;
    }
    int& slot = c.side == Side::kLeft ? it->left : it->right;
    if (slot >= 0) {
      fail("cameras[" + std::to_string(i) + "].side",
           "pair '" + c.pair + "' already has a " + ToString(c.side) + " camera ('" +
               cameras[slot].id + "'); expected exactly one left and one right camera");
    }
    slot = static_cast<int>(i);
  }
  for (const StereoPair& p : derived) {
    if (p.left < 0 || p.right < 0) {
      fail("cameras", "pair '" + p.id + "' has no " + (p.left < 0 ? "left" : "right") +
                          " camera; expected exactly one left and one right camera");
    }
  }
  if (derived.size() < 2) fail("cameras", "expected at least 2 stereo pairs, got 1");
  return derived;
}

void WriteVector(cv::FileStorage& fs, const std::string& name, const Eigen::Vector3d& v) {
  fs << name << "[:" << v.x() << v.y() << v.z() << "]";
}

void WriteBoard(cv::FileStorage& fs, const std::string& name, const Board& b) {
  fs << name << "{";
  fs << "type" << ToString(b.type) << "cols" << b.cols << "rows" << b.rows << "square_mm"
     << b.square_mm;
  if (b.gap_mm > 0.) fs << "gap_mm" << b.gap_mm;
  if (b.circle_diameter_mm > 0.) fs << "circle_diameter_mm" << b.circle_diameter_mm;
  fs << "}";
}

}  // namespace

namespace {
Rig FromStorage(const cv::FileStorage& fs, const std::filesystem::path& file);
}  // namespace

Rig Rig::Load(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    throw InputError(file, "", "rig description not found (expected a rig.yaml file)");
  }
  return Parse(ReadCheckedYaml(file, 1u << 20), file);
}

Rig Rig::Parse(const std::string& yaml, const std::filesystem::path& name) {
  CheckYamlSyntax(yaml, name);
  cv::FileStorage fs;
  try {
    fs.open(yaml, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  } catch (const cv::Exception& e) {
    throw InputError(name, "", "not valid OpenCV FileStorage YAML (" + e.err + ")");
  } catch (const std::exception& e) {
    throw InputError(name, "", std::string("not valid OpenCV FileStorage YAML (") + e.what() + ")");
  }
  if (!fs.isOpened()) throw InputError(name, "", "cannot be parsed as OpenCV FileStorage YAML");
  try {
    return FromStorage(fs, name);
  } catch (const cv::Exception& e) {
    // A node of an unexpected kind that no check above caught (OpenCV asserts).
    throw InputError(name, "", "unexpected structure (" + e.err + ")");
  }
}

namespace {

std::vector<Camera> ReadCameras(const Reader& r, const cv::FileNode& root) {
  std::vector<Camera> cameras;
  cv::FileNode cams = r.Required(root, "cameras", "cameras");
  if (!cams.isSeq()) r.Fail("cameras", "expected a list of cameras");
  for (int i = 0; i < static_cast<int>(cams.size()); ++i) {
    const std::string key = "cameras[" + std::to_string(i) + "]";
    cv::FileNode c = cams[i];
    if (!c.isMap()) r.Fail(key, "expected a map with id, pair, side, serial");
    Camera cam;
    cam.id = r.String(r.Required(c, "id", key + ".id"), key + ".id");
    cam.pair = r.String(r.Required(c, "pair", key + ".pair"), key + ".pair");
    std::string side = r.String(r.Required(c, "side", key + ".side"), key + ".side");
    if (side == "left") {
      cam.side = Side::kLeft;
    } else if (side == "right") {
      cam.side = Side::kRight;
    } else {
      r.Fail(key + ".side", "expected 'left' or 'right', got '" + side + "'");
    }
    if (cv::FileNode s = r.Optional(c, "serial", key + ".serial"); !s.empty())
      cam.serial = r.String(s, key + ".serial");
    cameras.push_back(cam);
  }
  return cameras;
}

// The stereo views' board (not the dual-circle world board) and the world board (the stereo
// board when not given).
void ReadBoards(const Reader& r, const cv::FileNode& root, Rig& rig) {
  rig.board = r.ParseBoard(r.Required(root, "board", "board"), "board");
  if (rig.board.type == BoardType::kDualCircles) {
    r.Fail("board.type",
           "dual_circles is a world board (world_board:); the stereo views need "
           "'chessboard' or 'circles_asymmetric'");
  }
  if (cv::FileNode wb = r.Optional(root, "world_board", "world_board"); !wb.empty()) {
    rig.world_board = r.ParseBoard(wb, "world_board");
    rig.world_board_given = true;
  } else {
    rig.world_board = rig.board;
  }
}

Specimen ReadSpecimen(const Reader& r, const cv::FileNode& root) {
  cv::FileNode sp = r.Required(root, "specimen", "specimen");
  if (!sp.isMap()) r.Fail("specimen", "expected a map");
  Specimen s;
  s.nominal_diameter_mm =
      r.Number(r.Required(sp, "nominal_diameter_mm", "specimen.nominal_diameter_mm"),
               "specimen.nominal_diameter_mm");
  s.up_world = r.UnitVector(r.Required(sp, "up_world", "specimen.up_world"), "specimen.up_world");
  s.base_point_world = r.Vector3(r.Required(sp, "base_point_world", "specimen.base_point_world"),
                                 "specimen.base_point_world");
  cv::FileNode sections = r.Required(sp, "sections_mm", "specimen.sections_mm");
  if (!sections.isSeq() || sections.size() == 0) {
    r.Fail("specimen.sections_mm", "expected a non-empty list of heights in mm");
  }
  for (int i = 0; i < static_cast<int>(sections.size()); ++i) {
    s.sections_mm.push_back(
        r.Number(sections[i], "specimen.sections_mm[" + std::to_string(i) + "]"));
  }
  cv::FileNode roi = r.Required(sp, "roi_world", "specimen.roi_world");
  s.roi_world.min =
      r.Vector3(r.Required(roi, "min", "specimen.roi_world.min"), "specimen.roi_world.min");
  s.roi_world.max =
      r.Vector3(r.Required(roi, "max", "specimen.roi_world.max"), "specimen.roi_world.max");
  if (cv::FileNode h = r.Optional(sp, "height_mm", "specimen.height_mm"); !h.empty()) {
    s.height_mm = r.Number(h, "specimen.height_mm");
  }
  return s;
}

// The optional acquisition: settings over their defaults.
void ReadAcquisition(const Reader& r, const cv::FileNode& acq, Acquisition& a) {
  auto number = [&](const char* name, auto& out) {
    if (cv::FileNode n = r.Optional(acq, name, std::string("acquisition.") + name); !n.empty()) {
      out = r.Number(n, std::string("acquisition.") + name);
    }
  };
  auto integer = [&](const char* name, std::optional<int>& out) {
    if (cv::FileNode n = r.Optional(acq, name, std::string("acquisition.") + name); !n.empty()) {
      out = r.Integer(n, std::string("acquisition.") + name);
    }
  };
  auto text = [&](const char* name, std::string& out) {
    if (cv::FileNode n = r.Optional(acq, name, std::string("acquisition.") + name); !n.empty()) {
      out = r.String(n, std::string("acquisition.") + name);
    }
  };
  number("interval_s", a.interval_s);
  number("exposure_us", a.exposure_us);
  number("gain_db", a.gain_db);
  number("timeout_s", a.timeout_s);
  number("skew_tolerance_ms", a.skew_tolerance_ms);
  text("pixel_format", a.pixel_format);
  text("trigger", a.trigger);
  text("trigger_line", a.trigger_line);
  integer("width", a.width);
  integer("height", a.height);
  integer("packet_size", a.packet_size);
  integer("socket_buffer_bytes", a.socket_buffer_bytes);
  integer("frame_retention_ms", a.frame_retention_ms);
}

// root[key] as a list of strings (empty when absent).
std::vector<std::string> ReadTexts(const Reader& r, const cv::FileNode& root, const char* key) {
  std::vector<std::string> out;
  const cv::FileNode n = r.Optional(root, key, key);
  if (n.empty() || n.isNone()) return out;
  if (!n.isSeq()) r.Fail(key, "expected a list of strings");
  for (int i = 0; i < static_cast<int>(n.size()); ++i) {
    out.push_back(r.String(n[i], fmt::format("{}[{}]", key, i)));
  }
  return out;
}

Rig FromStorage(const cv::FileStorage& fs, const std::filesystem::path& file) {
  Rig rig;
  Reader r(file);
  cv::FileNode root = fs.root();
  if (cv::FileNode u = r.Optional(root, "units", "units"); !u.empty()) {
    rig.units = r.String(u, "units");
    if (rig.units != "mm") r.Fail("units", "expected 'mm', got '" + rig.units + "'");
  }
  rig.cameras = ReadCameras(r, root);
  ReadBoards(r, root, rig);
  rig.specimen = ReadSpecimen(r, root);
  if (cv::FileNode lasers = r.Optional(root, "lasers", "lasers"); !lasers.empty()) {
    if (cv::FileNode axis = r.Optional(lasers, "axis_world", "lasers.axis_world"); !axis.empty()) {
      rig.lasers.axis_world = r.UnitVector(axis, "lasers.axis_world");
    }
  }
  if (cv::FileNode acq = r.Optional(root, "acquisition", "acquisition"); !acq.empty()) {
    ReadAcquisition(r, acq, rig.acquisition);
  }
  if (cv::FileNode drift = r.Optional(root, "drift", "drift"); !drift.empty()) {
    if (cv::FileNode n = r.Optional(drift, "alarm_mm", "drift.alarm_mm"); !n.empty()) {
      rig.drift.alarm_mm = r.Number(n, "drift.alarm_mm");
    }
  }
  rig.gauges = ReadTexts(r, root, "gauges");
  rig.extensometers = ReadTexts(r, root, "extensometers");
  rig.pairs = DerivePairs(rig.cameras, file);
  rig.Validate(file);
  return rig;
}

}  // namespace

void Rig::Validate(const std::filesystem::path& file) const {
  auto fail = [&](const std::string& key, const std::string& what) {
    throw InputError(file, key, what);
  };
  if (cameras.size() < 4) {
    fail("cameras", "expected at least 2 stereo pairs (4 cameras), got " +
                        std::to_string(cameras.size()) + " camera(s)");
  }
  std::set<std::string> ids;
  std::set<std::string> serials;
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    const Camera& c = cameras[i];
    const std::string key = "cameras[" + std::to_string(i) + "]";
    if (c.id.empty()) fail(key + ".id", "expected a non-empty camera id");
    if (c.id.find_first_of("/\\ ") != std::string::npos) {
      fail(key + ".id",
           "expected an id usable in file names (no '/', '\\' or spaces), got '" + c.id + "'");
    }
    if (!ids.insert(c.id).second) fail(key + ".id", "duplicate camera id '" + c.id + "'");
    if (!c.serial.empty() && !serials.insert(c.serial).second) {
      fail(key + ".serial", "duplicate camera serial '" + c.serial + "'");
    }
    if (c.pair.empty()) fail(key + ".pair", "expected a non-empty pair id");
  }
  if (DerivePairs(cameras, file).size() != pairs.size()) {
    fail("cameras", "pairs do not match the cameras' pair ids");
  }

  const Specimen& s = specimen;
  if (s.nominal_diameter_mm <= 0) {
    fail("specimen.nominal_diameter_mm", "expected a diameter > 0 mm");
  }
  for (int a = 0; a < 3; ++a) {
    if (s.roi_world.min[a] >= s.roi_world.max[a]) {
      fail("specimen.roi_world",
           "expected min < max on every axis (axis " + std::string(1, "xyz"[a]) + ")");
    }
  }
  if (s.height_mm && *s.height_mm <= 0) fail("specimen.height_mm", "expected a height > 0 mm");
  for (std::size_t i = 0; i < s.sections_mm.size(); ++i) {
    const double h = s.sections_mm[i];
    const std::string key = "specimen.sections_mm[" + std::to_string(i) + "]";
    if (h <= 0)
      fail(key, "expected a height above the base plane (> 0 mm), got " + fmt::format("{:g}", h));
    if (s.height_mm && h >= *s.height_mm) {
      fail(key, "section at " + fmt::format("{:g}", h) + " mm is above the specimen top (" +
                    fmt::format("{:g}", *s.height_mm) + " mm)");
    }
    const Eigen::Vector3d p = s.base_point_world + h * s.up_world;
    if (!s.roi_world.Contains(p)) {
      fail(key, "section at " + fmt::format("{:g}", h) +
                    " mm lies outside specimen.roi_world (the part of the specimen seen)");
    }
  }
  if (std::abs(lasers.axis_world.dot(s.up_world)) > 0.99) {
    fail("lasers.axis_world", "expected a direction across the specimen, not along up_world");
  }
  if (acquisition.interval_s <= 0) fail("acquisition.interval_s", "expected an interval > 0 s");
  if (acquisition.trigger != "software" && acquisition.trigger != "hardware") {
    fail("acquisition.trigger", "expected software or hardware, got '" + acquisition.trigger + "'");
  }
  if (acquisition.pixel_format != "Mono8" && acquisition.pixel_format != "Mono16") {
    fail("acquisition.pixel_format",
         "expected Mono8 or Mono16 (the record stores mono PNGs), got '" +
             acquisition.pixel_format + "'");
  }
  if (acquisition.timeout_s <= 0) fail("acquisition.timeout_s", "expected a timeout > 0 s");
  for (const auto& [key, v] : {std::pair{"acquisition.width", acquisition.width},
                               std::pair{"acquisition.height", acquisition.height},
                               std::pair{"acquisition.packet_size", acquisition.packet_size}}) {
    if (v && *v <= 0) fail(key, "expected a positive number of pixels / bytes");
  }
  if (acquisition.frame_retention_ms && *acquisition.frame_retention_ms <= 0) {
    fail("acquisition.frame_retention_ms", "expected a time > 0 ms");
  }
  if (!(drift.alarm_mm > 0.)) fail("drift.alarm_mm", "expected a distance > 0 mm");
}

int Rig::CameraIndex(const std::string& id) const {
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    if (cameras[i].id == id) return static_cast<int>(i);
  }
  return -1;
}

const StereoPair* Rig::Pair(const std::string& id) const {
  for (const StereoPair& p : pairs) {
    if (p.id == id) return &p;
  }
  return nullptr;
}

void Rig::Save(const std::filesystem::path& file) const {
  cv::FileStorage fs(file.string(), cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
  if (!fs.isOpened()) throw Error("cannot write " + file.string());
  fs << "units" << units;
  fs << "cameras"
     << "[";
  for (const Camera& c : cameras) {
    fs << "{:"
       << "id" << c.id << "pair" << c.pair << "side" << ToString(c.side) << "serial" << c.serial
       << "}";
  }
  fs << "]";
  WriteBoard(fs, "board", board);
  if (world_board_given) WriteBoard(fs, "world_board", world_board);
  fs << "specimen"
     << "{";
  fs << "nominal_diameter_mm" << specimen.nominal_diameter_mm;
  WriteVector(fs, "up_world", specimen.up_world);
  WriteVector(fs, "base_point_world", specimen.base_point_world);
  fs << "sections_mm"
     << "[:";
  for (double h : specimen.sections_mm) fs << h;
  fs << "]";
  fs << "roi_world"
     << "{:";
  WriteVector(fs, "min", specimen.roi_world.min);
  WriteVector(fs, "max", specimen.roi_world.max);
  fs << "}";
  if (specimen.height_mm) fs << "height_mm" << *specimen.height_mm;
  fs << "}";
  fs << "lasers"
     << "{";
  WriteVector(fs, "axis_world", lasers.axis_world);
  fs << "}";
  fs << "acquisition"
     << "{"
     << "interval_s" << acquisition.interval_s << "pixel_format" << acquisition.pixel_format
     << "trigger" << acquisition.trigger << "trigger_line" << acquisition.trigger_line
     << "timeout_s" << acquisition.timeout_s << "skew_tolerance_ms"
     << acquisition.skew_tolerance_ms;
  if (acquisition.exposure_us) fs << "exposure_us" << *acquisition.exposure_us;
  if (acquisition.gain_db) fs << "gain_db" << *acquisition.gain_db;
  if (acquisition.width) fs << "width" << *acquisition.width;
  if (acquisition.height) fs << "height" << *acquisition.height;
  if (acquisition.packet_size) fs << "packet_size" << *acquisition.packet_size;
  if (acquisition.socket_buffer_bytes) {
    fs << "socket_buffer_bytes" << *acquisition.socket_buffer_bytes;
  }
  if (acquisition.frame_retention_ms) {
    fs << "frame_retention_ms" << *acquisition.frame_retention_ms;
  }
  fs << "}";
  fs << "drift"
     << "{"
     << "alarm_mm" << drift.alarm_mm << "}";
  auto write_texts = [&fs](const char* key, const std::vector<std::string>& texts) {
    if (texts.empty()) return;
    fs << key << "[";
    for (const std::string& t : texts) fs << t;
    fs << "]";
  };
  write_texts("gauges", gauges);
  write_texts("extensometers", extensometers);
  fs.release();
}

}  // namespace tubescope
