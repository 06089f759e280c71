#include "analysis/fields/frame_field.h"

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>

#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace tubescope {
namespace {

constexpr const char* kMagic = "tubescope-field 1";

// Every column of the file: the point's id and pair, the value columns, the seeds, the links.
// The links' columns came later: a file without them reads as tracked against the reference.
struct FileColumns {
  std::vector<std::string> names;
  std::vector<bool> required;  // per name: must be in a file
  std::vector<double> Row(const FieldPoint& p) const;
  void Set(FieldPoint& p, const std::vector<double>& row,
           const std::vector<std::ptrdiff_t>& index) const;
};

std::array<double SubsetWarp::*, 6> WarpMembers() {
  return {&SubsetWarp::u,  &SubsetWarp::v,  &SubsetWarp::ux,
          &SubsetWarp::uy, &SubsetWarp::vx, &SubsetWarp::vy};
}
constexpr std::array<const char*, 6> kWarpNames{"u", "v", "ux", "uy", "vx", "vy"};

std::array<double TrackLink::*, 6> LinkMembers() {
  return {&TrackLink::anchor_x_px,      &TrackLink::anchor_y_px, &TrackLink::chain_sigma_u_px,
          &TrackLink::chain_sigma_v_px, &TrackLink::sigma_u_px,  &TrackLink::sigma_v_px};
}
constexpr std::array<const char*, 6> kLinkNames{"anchor_x_px",      "anchor_y_px",
                                                "chain_sigma_u_px", "chain_sigma_v_px",
                                                "sigma_u_px",       "sigma_v_px"};

FileColumns AllColumns() {
  FileColumns c;
  auto add = [&](std::string name, bool required) {
    c.names.push_back(std::move(name));
    c.required.push_back(required);
  };
  add("point", true);
  add("pair", true);
  for (const FieldColumn& f : FieldColumns()) add(f.name, !f.since_v14);
  for (const char* cam : {"left", "right"}) {
    for (const char* w : kWarpNames) add(std::string("seed_") + cam + "_" + w, true);
  }
  for (const char* cam : {"left", "right"}) {
    for (const char* w : kLinkNames) add(std::string("link_") + cam + "_" + w, false);
  }
  return c;
}

std::vector<double> FileColumns::Row(const FieldPoint& p) const {
  std::vector<double> row{static_cast<double>(p.id), static_cast<double>(p.pair)};
  for (const FieldColumn& f : FieldColumns()) row.push_back(p.*f.member);
  for (const SubsetWarp* w : {&p.seed_left, &p.seed_right}) {
    for (auto m : WarpMembers()) row.push_back(w->*m);
  }
  for (const TrackLink* l : {&p.link_left, &p.link_right}) {
    for (auto m : LinkMembers()) row.push_back(l->*m);
  }
  return row;
}

void FileColumns::Set(FieldPoint& p, const std::vector<double>& row,
                      const std::vector<std::ptrdiff_t>& index) const {
  std::size_t k = 0;
  auto next = [&] {
    const std::ptrdiff_t i = index[k++];
    return i < 0 ? std::numeric_limits<double>::quiet_NaN() : row[static_cast<std::size_t>(i)];
  };
  p.id = static_cast<int>(next());
  p.pair = static_cast<int>(next());
  for (const FieldColumn& f : FieldColumns()) p.*f.member = next();
  for (SubsetWarp* w : {&p.seed_left, &p.seed_right}) {
    for (auto m : WarpMembers()) w->*m = next();
  }
  for (TrackLink* l : {&p.link_left, &p.link_right}) {
    for (auto m : LinkMembers()) l->*m = next();
  }
}

nlohmann::json Header(const FrameField& field, const FileColumns& columns) {
  nlohmann::json cameras = nlohmann::json::array();
  for (const CameraFieldStats& c : field.cameras) {
    cameras.push_back({{"camera", c.camera},
                       {"tracked", c.tracked},
                       {"lost", c.lost},
                       {"median_zncc", c.median_zncc},
                       {"reference_frame", c.reference_frame}});
  }
  nlohmann::json header = {{"frame", field.frame},
                           {"reference_frame", field.reference_frame},
                           {"reference_updates", field.reference_updates},
                           {"reanchors", field.reanchors},
                           {"points", field.points.size()},
                           {"columns", columns.names},
                           {"byte_order", "little-endian float64, row by row"},
                           {"cameras", cameras}};
  if (field.shifts) {
    nlohmann::json shifts = nlohmann::json::array();
    for (const AppliedShift& a : *field.shifts) {
      shifts.push_back({{"pair", a.pair},
                        {"x_mm", a.x_mm},
                        {"z_mm", a.z_mm},
                        {"since_frame", a.since_frame},
                        {"frames", a.frames}});
    }
    header["stagger_shifts"] = shifts;
  }
  return header;
}

}  // namespace

bool FieldPoint::followed() const { return std::isfinite(x); }
bool FieldPoint::has_strain() const { return std::isfinite(e_hoop); }

int FrameField::followed() const {
  return static_cast<int>(std::count_if(points.begin(), points.end(),
                                        [](const FieldPoint& p) { return p.followed(); }));
}

int FrameField::with_strain() const {
  return static_cast<int>(std::count_if(points.begin(), points.end(),
                                        [](const FieldPoint& p) { return p.has_strain(); }));
}

const FieldPoint* FrameField::PeakHoop() const {
  const FieldPoint* best = nullptr;
  for (const FieldPoint& p : points) {
    if (p.has_strain() && (!best || p.e_hoop > best->e_hoop)) best = &p;
  }
  return best;
}

const std::vector<FieldColumn>& FieldColumns() {
  using P = FieldPoint;
  static const std::vector<FieldColumn> columns = {
      {"x_ref_mm", "mm", &P::x_ref},
      {"height_mm", "mm", &P::y_ref},
      {"z_ref_mm", "mm", &P::z_ref},
      {"angle_deg", "deg", &P::angle_deg},
      {"left_x_px", "px", &P::left_x_px},
      {"left_y_px", "px", &P::left_y_px},
      {"x_mm", "mm", &P::x},
      {"y_mm", "mm", &P::y},
      {"z_mm", "mm", &P::z},
      {"u_radial_mm", "mm", &P::u_radial_mm},
      {"u_tangential_mm", "mm", &P::u_tangential_mm},
      {"u_axial_mm", "mm", &P::u_axial_mm},
      {"sigma_u_radial_mm", "mm", &P::sigma_u_radial_mm},
      {"sigma_u_tangential_mm", "mm", &P::sigma_u_tangential_mm},
      {"sigma_u_axial_mm", "mm", &P::sigma_u_axial_mm},
      {"e_hoop", "1", &P::e_hoop},
      {"e_axial", "1", &P::e_axial},
      {"e_shear", "1", &P::e_shear},
      {"e1", "1", &P::e1},
      {"e2", "1", &P::e2},
      {"e_angle_deg", "deg", &P::e_angle_deg},
      {"e_hoop_engineering", "1", &P::e_hoop_engineering},
      {"sigma_e_hoop", "1", &P::sigma_e_hoop},
      {"sigma_e_axial", "1", &P::sigma_e_axial},
      {"sigma_e_shear", "1", &P::sigma_e_shear},
      {"sigma_e1", "1", &P::sigma_e1, true},
      {"sigma_e2", "1", &P::sigma_e2, true},
      {"strain_window_mm", "mm", &P::strain_window_mm, true},
      {"zncc_left", "1", &P::zncc_left},
      {"zncc_right", "1", &P::zncc_right},
  };
  return columns;
}

void WriteFieldFile(const std::filesystem::path& file, const FrameField& field) {
  const FileColumns columns = AllColumns();
  WriteAtomically(file, [&](const std::filesystem::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out << kMagic << '\n' << Header(field, columns).dump() << '\n';
    for (const FieldPoint& p : field.points) {
      const std::vector<double> row = columns.Row(p);
      out.write(reinterpret_cast<const char*>(row.data()),
                static_cast<std::streamsize>(row.size() * sizeof(double)));
    }
    out.flush();
    if (!out) throw Error(WriteFailure(file));
  });
}

FrameField ReadFieldFile(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file, "", "a readable field file");
  std::string magic, header_line;
  std::getline(in, magic);
  if (magic != kMagic) throw InputError(file, 1, std::string("expected '") + kMagic + "'");
  std::getline(in, header_line);
  const nlohmann::json header = nlohmann::json::parse(header_line, nullptr, false);
  if (header.is_discarded() || !header.contains("columns") || !header.contains("points")) {
    throw InputError(file, 2, "expected the JSON header with 'columns' and 'points'");
  }
  const auto names = header["columns"].get<std::vector<std::string>>();
  const FileColumns columns = AllColumns();
  std::vector<std::ptrdiff_t> index;
  for (std::size_t k = 0; k < columns.names.size(); ++k) {
    const std::string& n = columns.names[k];
    const auto it = std::find(names.begin(), names.end(), n);
    if (it == names.end() && columns.required[k]) {
      throw InputError(file, "columns", "a column '" + n + "'");
    }
    index.push_back(it == names.end() ? -1 : it - names.begin());
  }
  FrameField field;
  field.frame = header.value("frame", 0);
  field.reference_frame = header.value("reference_frame", 0);
  field.reference_updates = header.value("reference_updates", 0);
  field.reanchors = header.value("reanchors", 0);
  for (const auto& c : header.value("cameras", nlohmann::json::array())) {
    field.cameras.push_back({c.value("camera", ""), c.value("tracked", 0), c.value("lost", 0),
                             c.value("median_zncc", 0.),
                             c.value("reference_frame", field.reference_frame)});
  }
  if (header.contains("stagger_shifts")) {
    field.shifts.emplace();
    for (const auto& a : header["stagger_shifts"]) {
      field.shifts->push_back({a.value("pair", ""), a.value("x_mm", 0.), a.value("z_mm", 0.),
                               a.value("since_frame", field.reference_frame),
                               a.value("frames", 1)});
    }
  }
  const auto n = header["points"].get<std::size_t>();
  std::vector<double> row(names.size());
  field.points.resize(n);
  for (FieldPoint& p : field.points) {
    in.read(reinterpret_cast<char*>(row.data()),
            static_cast<std::streamsize>(row.size() * sizeof(double)));
    if (!in) throw InputError(file, "", fmt::format("{} points of {} columns", n, names.size()));
    columns.Set(p, row, index);
  }
  return field;
}

}  // namespace tubescope
