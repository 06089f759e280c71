#include "reports/mesh_export.h"

#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkIdList.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLPolyDataWriter.h>

#include <fmt/core.h>

#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace tubescope {

void SavePvd(const std::filesystem::path& file,
             const std::vector<std::pair<double, std::string>>& datasets) {
  std::string pvd =
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
  for (const auto& [t, name] : datasets) {
    pvd += fmt::format("  <DataSet timestep=\"{:.6f}\" part=\"0\" file=\"{}\"/>\n", t, name);
  }
  WriteTextAtomically(file, pvd + "</Collection>\n</VTKFile>\n");
}

void SaveVtp(const TriangleMesh& mesh, const std::filesystem::path& file) {
  vtkNew<vtkPoints> points;
  points->SetDataTypeToFloat();
  points->SetNumberOfPoints(static_cast<vtkIdType>(mesh.vertices.size()));
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Eigen::Vector3f& v = mesh.vertices[i];
    points->SetPoint(static_cast<vtkIdType>(i), v.x(), v.y(), v.z());
  }
  vtkNew<vtkCellArray> cells;
  for (const Eigen::Vector3i& f : mesh.faces) {
    const vtkIdType ids[3] = {f[0], f[1], f[2]};
    cells->InsertNextCell(3, ids);
  }
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(points);
  poly->SetPolys(cells);
  if (mesh.deviation_mm.size() == mesh.vertices.size() && !mesh.vertices.empty()) {
    vtkNew<vtkFloatArray> dev;
    dev->SetName("deviation_mm");
    dev->SetNumberOfValues(static_cast<vtkIdType>(mesh.deviation_mm.size()));
    for (std::size_t i = 0; i < mesh.deviation_mm.size(); ++i) {
      dev->SetValue(static_cast<vtkIdType>(i), mesh.deviation_mm[i]);
    }
    poly->GetPointData()->SetScalars(dev);
  }
  WriteAtomically(file, [&](const std::filesystem::path& tmp) {
    vtkNew<vtkXMLPolyDataWriter> writer;
    writer->SetFileName(tmp.c_str());
    writer->SetInputData(poly);
    writer->SetDataModeToBinary();
    writer->SetCompressorTypeToZLib();
    if (writer->Write() != 1) throw Error(file.string() + ": VTK could not write the .vtp");
  });
}

TriangleMesh LoadVtp(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    throw InputError(file, "", "a .vtp mesh file (not found)");
  }
  vtkNew<vtkXMLPolyDataReader> reader;
  reader->SetFileName(file.c_str());
  reader->Update();
  vtkPolyData* poly = reader->GetOutput();
  if (reader->GetErrorCode() != 0 || !poly || poly->GetNumberOfPoints() == 0) {
    throw InputError(file, "", "a VTK XML PolyData file with points");
  }
  TriangleMesh mesh;
  mesh.vertices.reserve(static_cast<std::size_t>(poly->GetNumberOfPoints()));
  for (vtkIdType i = 0; i < poly->GetNumberOfPoints(); ++i) {
    double p[3];
    poly->GetPoint(i, p);
    mesh.vertices.emplace_back(static_cast<float>(p[0]), static_cast<float>(p[1]),
                               static_cast<float>(p[2]));
  }
  vtkNew<vtkIdList> ids;
  vtkCellArray* polys = poly->GetPolys();
  polys->InitTraversal();
  while (polys->GetNextCell(ids)) {
    if (ids->GetNumberOfIds() != 3) {
      throw InputError(
          file, "Polys",
          "triangles (found a polygon with " + std::to_string(ids->GetNumberOfIds()) + " points)");
    }
    mesh.faces.emplace_back(static_cast<int>(ids->GetId(0)), static_cast<int>(ids->GetId(1)),
                            static_cast<int>(ids->GetId(2)));
  }
  if (vtkDataArray* dev = poly->GetPointData()->GetArray("deviation_mm")) {
    for (vtkIdType i = 0; i < dev->GetNumberOfTuples(); ++i) {
      mesh.deviation_mm.push_back(static_cast<float>(dev->GetTuple1(i)));
    }
  }
  return mesh;
}

}  // namespace tubescope
