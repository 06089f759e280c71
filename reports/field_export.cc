#include "reports/field_export.h"

#include <vtkDoubleArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkVertexGlyphFilter.h>
#include <vtkXMLPolyDataWriter.h>

#include <cmath>
#include <fstream>
#include <map>

#include <fmt/core.h>

#include "analysis/fields/frame_field.h"
#include "analysis/results/field_store.h"
#include "core/database/run_store.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"
#include "reports/field_frames.h"
#include "reports/mesh_export.h"

namespace tubescope {
namespace fs = std::filesystem;

namespace {

std::string Cell(double v) { return std::isfinite(v) ? fmt::format("{:.9g}", v) : ""; }

void WriteVtpFrame(const FrameField& field, const fs::path& file) {
  vtkNew<vtkPoints> points;
  std::vector<const FieldPoint*> kept;
  for (const FieldPoint& p : field.points) {
    if (!p.followed()) continue;
    points->InsertNextPoint(p.x, p.y, p.z);
    kept.push_back(&p);
  }
  vtkNew<vtkPolyData> cloud;
  cloud->SetPoints(points);
  auto add = [&](const char* name, auto value) {
    vtkNew<vtkDoubleArray> a;
    a->SetName(name);
    a->SetNumberOfValues(static_cast<vtkIdType>(kept.size()));
    for (std::size_t i = 0; i < kept.size(); ++i) a->SetValue(static_cast<vtkIdType>(i), value(*kept[i]));
    cloud->GetPointData()->AddArray(a);
  };
  add("point", [](const FieldPoint& p) { return static_cast<double>(p.id); });
  add("pair", [](const FieldPoint& p) { return static_cast<double>(p.pair); });
  for (const FieldColumn& c : FieldColumns()) {
    add(c.name, [&c](const FieldPoint& p) { return p.*c.member; });
  }
  cloud->GetPointData()->SetActiveScalars("e_hoop");
  vtkNew<vtkVertexGlyphFilter> vertices;  // one vertex cell a point, so ParaView draws them
  vertices->SetInputData(cloud);
  vertices->Update();
  WriteAtomically(file, [&](const fs::path& tmp) {
    vtkNew<vtkXMLPolyDataWriter> writer;
    writer->SetFileName(tmp.c_str());
    writer->SetInputData(vertices->GetOutput());
    writer->SetDataModeToBinary();
    writer->SetCompressorTypeToZLib();
    if (writer->Write() != 1) throw Error(file.string() + ": VTK could not write the .vtp");
  });
}

}  // namespace

int WriteStrainCsv(const TestRecord& record, Database& db, const fs::path& file) {
  const FieldFrames frames(record, db);
  std::string out = "frame,timestamp_s,reference_frame,point,pair";
  for (const FieldColumn& c : FieldColumns()) out += std::string(",") + c.name;
  out += "\n";
  for (const FieldFrameRef& f : frames.frames()) {
    const FrameField field = frames.Load(f);
    for (const FieldPoint& p : field.points) {
      out += fmt::format("{},{:.6f},{},{},{}", field.frame, f.timestamp_s, field.reference_frame,
                         p.id, p.pair);
      for (const FieldColumn& c : FieldColumns()) out += "," + Cell(p.*c.member);
      out += "\n";
    }
  }
  WriteTextAtomically(file, out);
  return static_cast<int>(frames.frames().size());
}

int WriteFieldsVtp(const TestRecord& record, Database& db, const fs::path& dir) {
  const FieldFrames frames(record, db);
  std::vector<std::pair<double, std::string>> datasets;
  for (const FieldFrameRef& f : frames.frames()) {
    const std::string name = fmt::format("fields_{:06d}.vtp", f.frame);
    WriteVtpFrame(frames.Load(f), dir / name);
    datasets.emplace_back(f.timestamp_s, name);
  }
  SavePvd(dir / "fields.pvd", datasets);
  return static_cast<int>(frames.frames().size());
}

}  // namespace tubescope
