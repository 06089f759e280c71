// Stage 6: normals oriented outward from the specimen axis, Poisson surface reconstruction
// (PCL), trimming of the faces Poisson invents where there were no points (PCL's Poisson does
// not return sample densities, so faces with a vertex farther than `trim_distance_mm` from
// every input point are removed), and the radial deviation from a fitted cylinder per vertex.
#pragma once

#include <Eigen/Core>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "core/util/options.h"

namespace tubescope {

struct MeshOptions {
  double voxel_mm = 4.0;          // the cloud is thinned to this grid before meshing; 0 = not
  int normal_neighbours = 24;     // k nearest neighbours for the normals
  int poisson_depth = 8;          // octree depth (cell = bounding box / 2^depth)
  float samples_per_node = 4.f;   // >1 for noisy clouds (PCL default 1)
  float point_weight = 4.f;       // screening weight (PCL default 4)
  double trim_distance_mm = 4.0;  // 0 = keep every face
  // After trimming, connected pieces with fewer faces than this fraction of the largest piece
  // are removed (the floating fragments stereo streaks at the silhouettes leave); 0 = keep.
  double min_fragment_fraction = 0.02;
  int threads = 2;

  template <class Self, class Visit>
  static void Fields(Self& s, Visit& v) {
    v("voxel_mm", s.voxel_mm);
    v("normal_neighbours", s.normal_neighbours);
    v("poisson_depth", s.poisson_depth);
    v("samples_per_node", s.samples_per_node);
    v("point_weight", s.point_weight);
    v("trim_distance_mm", s.trim_distance_mm);
    v("min_fragment_fraction", s.min_fragment_fraction);
    v("threads", s.threads);
  }
  void Check() const;
};

struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> faces;
  std::vector<float> deviation_mm;  // per vertex; empty until SetRadialDeviation
};

struct MeshResult {
  bool ok = false;
  std::string message;
  TriangleMesh mesh;
  std::size_t faces_before_trim = 0;
  std::size_t fragments_removed = 0, fragment_faces_removed = 0;
};

// Removes the connected pieces (faces sharing vertices) with fewer faces than `fraction` of
// the largest one, and the vertices no face uses any more (deviation kept in step). Returns
// {pieces removed, faces removed}.
std::pair<std::size_t, std::size_t> RemoveSmallFragments(TriangleMesh& mesh, double fraction);

// `axis_point`, `axis_dir`: the specimen axis; normals are turned to point away from it.
MeshResult BuildSurfaceMesh(const std::vector<Eigen::Vector3f>& points,
                            const Eigen::Vector3d& axis_point, const Eigen::Vector3d& axis_dir,
                            const MeshOptions& options = {});

// deviation = distance from the axis - radius, per vertex.
void SetRadialDeviation(TriangleMesh& mesh, const Eigen::Vector3d& axis_point,
                        const Eigen::Vector3d& axis_dir, double radius_mm);

// Binary little-endian PLY: x, y, z, deviation (float) per vertex, triangles; written
// atomically. ParaView and VTK's PLY reader show `deviation` as a point scalar.
void SavePly(const TriangleMesh& mesh, const std::filesystem::path& file,
             const std::string& comment = "");
// Reads what SavePly writes (tests, viewers). Throws InputError naming the file.
TriangleMesh LoadPly(const std::filesystem::path& file);

}  // namespace tubescope
