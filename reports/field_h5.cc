// The fields as HDF5 (HDF5's C library stays in this file). Layout (docs/record-format.md):
// root attributes `format` ("tubescope-fields 1"), `record`, `reference_frame`; datasets
// /frame_index (the frame numbers) and /timestamps_s; a group /frames/NNNNNN per frame with
// attributes `frame`, `timestamp_s`, `reference_frame` and one 1-D dataset per column (`point`
// and `pair` int32, the rest float64 with a `units` attribute), gzip-compressed.
#include <hdf5.h>

#include <fmt/core.h>

#include "reports/field_export.h"
#include "reports/field_frames.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace tubescope {
namespace fs = std::filesystem;

namespace {

// Closes an HDF5 handle when it leaves scope.
struct H5 {
  hid_t id;
  herr_t (*close)(hid_t);
  H5(hid_t i, herr_t (*c)(hid_t), const fs::path& file, const char* what) : id(i), close(c) {
    if (id < 0) throw Error(fmt::format("{}: HDF5 could not create {}", file.string(), what));
  }
  ~H5() { close(id); }
  H5(const H5&) = delete;
  H5& operator=(const H5&) = delete;
};

void ScalarAttribute(hid_t obj, const char* name, hid_t type, const void* value,
                     const fs::path& file) {
  const H5 space(H5Screate(H5S_SCALAR), H5Sclose, file, "a dataspace");
  const H5 attr(H5Acreate2(obj, name, type, space.id, H5P_DEFAULT, H5P_DEFAULT), H5Aclose, file,
                name);
  if (H5Awrite(attr.id, type, value) < 0) throw Error(file.string() + ": HDF5 write of " + name);
}

void TextAttribute(hid_t obj, const char* name, const std::string& text, const fs::path& file) {
  const H5 type(H5Tcopy(H5T_C_S1), H5Tclose, file, "a string type");
  H5Tset_size(type.id, std::max<std::size_t>(1, text.size()));
  ScalarAttribute(obj, name, type.id, text.c_str(), file);
}

// A 1-D dataset `name` in `group` of `n` values of `mem_type` stored as `file_type`.
void Dataset(hid_t group, const char* name, hid_t file_type, hid_t mem_type, std::size_t n,
             const void* data, const char* units, const fs::path& file) {
  const hsize_t dims[1] = {static_cast<hsize_t>(n)};
  const H5 space(H5Screate_simple(1, dims, nullptr), H5Sclose, file, "a dataspace");
  const H5 props(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, file, "dataset properties");
  if (n > 0) {
    H5Pset_chunk(props.id, 1, dims);
    H5Pset_deflate(props.id, 4);
  }
  const H5 ds(H5Dcreate2(group, name, file_type, space.id, H5P_DEFAULT, props.id, H5P_DEFAULT),
              H5Dclose, file, name);
  if (n > 0 && H5Dwrite(ds.id, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0) {
    throw Error(file.string() + ": HDF5 write of " + name);
  }
  if (units) TextAttribute(ds.id, "units", units, file);
}

void WriteFrame(hid_t frames_group, const FieldFrameRef& ref, const FrameField& field,
                const fs::path& file) {
  const std::string name = fmt::format("{:06d}", field.frame);
  const H5 g(H5Gcreate2(frames_group, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
             H5Gclose, file, name.c_str());
  ScalarAttribute(g.id, "frame", H5T_NATIVE_INT, &field.frame, file);
  ScalarAttribute(g.id, "reference_frame", H5T_NATIVE_INT, &field.reference_frame, file);
  ScalarAttribute(g.id, "timestamp_s", H5T_NATIVE_DOUBLE, &ref.timestamp_s, file);
  const std::size_t n = field.points.size();
  std::vector<int> ids(n), pairs(n);
  for (std::size_t i = 0; i < n; ++i) {
    ids[i] = field.points[i].id;
    pairs[i] = field.points[i].pair;
  }
  Dataset(g.id, "point", H5T_STD_I32LE, H5T_NATIVE_INT, n, ids.data(), nullptr, file);
  Dataset(g.id, "pair", H5T_STD_I32LE, H5T_NATIVE_INT, n, pairs.data(), nullptr, file);
  std::vector<double> values(n);
  for (const FieldColumn& c : FieldColumns()) {
    for (std::size_t i = 0; i < n; ++i) values[i] = field.points[i].*c.member;
    Dataset(g.id, c.name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, n, values.data(), c.unit, file);
  }
}

}  // namespace

int WriteFieldsH5(const TestRecord& record, Database& db, const fs::path& file) {
  const FieldFrames frames(record, db);
  WriteAtomically(file, [&](const fs::path& tmp) {
    const H5 f(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose, file,
               "the file");
    TextAttribute(f.id, "format", "tubescope-fields 1", file);
    TextAttribute(f.id, "record", record.root().string(), file);
    const int reference = frames.frames().front().reference_frame;
    ScalarAttribute(f.id, "reference_frame", H5T_NATIVE_INT, &reference, file);
    std::vector<int> index;
    std::vector<double> times;
    for (const FieldFrameRef& r : frames.frames()) {
      index.push_back(r.frame);
      times.push_back(r.timestamp_s);
    }
    Dataset(f.id, "frame_index", H5T_STD_I32LE, H5T_NATIVE_INT, index.size(), index.data(),
            nullptr, file);
    Dataset(f.id, "timestamps_s", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, times.size(), times.data(),
            "s", file);
    const H5 g(H5Gcreate2(f.id, "frames", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose, file,
               "/frames");
    for (const FieldFrameRef& r : frames.frames()) WriteFrame(g.id, r, frames.Load(r), file);
  });
  return static_cast<int>(frames.frames().size());
}

}  // namespace tubescope
