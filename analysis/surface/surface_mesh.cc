#include "analysis/surface/surface_mesh.h"

#include <pcl/common/io.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>
#include <pcl/surface/poisson.h>

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <mutex>
#include <sstream>
#include <tuple>

#include <fmt/core.h>

#include "analysis/cloud/pcl_cloud.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace tubescope {
namespace {

// PCL's Poisson (3rdparty poisson4) printf()s "Vertex pair not in list" diagnostics to stdout
// for boundary cells, which would garble our command output: stdout is pointed at /dev/null
// while it runs. Process-wide, so serialized; nothing else of ours writes stdout meanwhile
// (progress goes to stderr).
class QuietStdout {
 public:
  QuietStdout() : lock_(Mutex()) {
    std::fflush(stdout);
    saved_ = ::dup(STDOUT_FILENO);
    const int null = ::open("/dev/null", O_WRONLY);
    if (saved_ >= 0 && null >= 0) ::dup2(null, STDOUT_FILENO);
    if (null >= 0) ::close(null);
  }
  ~QuietStdout() {
    std::fflush(stdout);
    if (saved_ >= 0) {
      ::dup2(saved_, STDOUT_FILENO);
      ::close(saved_);
    }
  }
  QuietStdout(const QuietStdout&) = delete;
  QuietStdout& operator=(const QuietStdout&) = delete;

 private:
  static std::mutex& Mutex() {
    static std::mutex m;
    return m;
  }
  std::lock_guard<std::mutex> lock_;
  int saved_ = -1;
};

}  // namespace

void MeshOptions::Check() const {
  options::ExpectNonNegative("voxel_mm", voxel_mm);
  options::ExpectInRange("normal_neighbours", normal_neighbours, 3, 1000);
  options::ExpectInRange("poisson_depth", poisson_depth, 2, 14);
  options::ExpectPositive("samples_per_node", samples_per_node);
  options::ExpectNonNegative("point_weight", point_weight);
  options::ExpectNonNegative("trim_distance_mm", trim_distance_mm);
  options::ExpectInRange("min_fragment_fraction", min_fragment_fraction, 0., 1.);
  options::ExpectInRange("threads", threads, 1, 1024);
}

namespace {

// The cloud's points with their normals (k nearest neighbours) turned outward from the axis
// through c along s; points without a finite normal are left out.
pcl::PointCloud<pcl::PointNormal>::Ptr OrientedNormals(
    const pcl::PointCloud<pcl::PointXYZ>::Ptr& cloud, const Eigen::Vector3f& c,
    const Eigen::Vector3f& s, const MeshOptions& o) {
  pcl::PointCloud<pcl::Normal> normals;
  pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> ne(o.threads);
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  ne.setSearchMethod(tree);
  ne.setInputCloud(cloud);
  ne.setKSearch(o.normal_neighbours);
  ne.compute(normals);
  pcl::PointCloud<pcl::PointNormal>::Ptr oriented(new pcl::PointCloud<pcl::PointNormal>);
  oriented->reserve(cloud->size());
  for (std::size_t i = 0; i < cloud->size(); ++i) {
    Eigen::Vector3f n = normals[i].getNormalVector3fMap();
    if (!n.allFinite()) continue;
    const Eigen::Vector3f p = (*cloud)[i].getVector3fMap();
    Eigen::Vector3f radial = p - c;
    radial -= radial.dot(s) * s;
    if (n.dot(radial) < 0.f) n = -n;
    pcl::PointNormal pn;
    pn.getVector3fMap() = p;
    pn.getNormalVector3fMap() = n;
    oriented->push_back(pn);
  }
  return oriented;
}

// The triangles of Poisson's mesh whose three vertices all lie within trim_distance_mm of an
// input point (every triangle when 0), with the vertices they use.
void KeepTrimmedFaces(const pcl::PointCloud<pcl::PointXYZ>::Ptr& cloud,
                      const pcl::PointCloud<pcl::PointNormal>& verts,
                      const std::vector<pcl::Vertices>& polys, const MeshOptions& o,
                      TriangleMesh& mesh) {
  std::vector<char> near(verts.size(), 1);
  if (o.trim_distance_mm > 0.) {
    pcl::KdTreeFLANN<pcl::PointXYZ> kd;
    kd.setInputCloud(cloud);
    std::vector<int> idx(1);
    std::vector<float> d2(1);
    const float limit2 = static_cast<float>(o.trim_distance_mm * o.trim_distance_mm);
    for (std::size_t i = 0; i < verts.size(); ++i) {
      pcl::PointXYZ q(verts[i].x, verts[i].y, verts[i].z);
      near[i] = kd.nearestKSearch(q, 1, idx, d2) == 1 && d2[0] <= limit2;
    }
  }
  std::vector<int> remap(verts.size(), -1);
  for (const pcl::Vertices& poly : polys) {
    if (poly.vertices.size() != 3) continue;
    const auto a = poly.vertices[0], b = poly.vertices[1], cidx = poly.vertices[2];
    if (!near[a] || !near[b] || !near[cidx]) continue;
    Eigen::Vector3i f;
    for (int k = 0; k < 3; ++k) {
      const auto v = poly.vertices[k];
      if (remap[v] < 0) {
        remap[v] = static_cast<int>(mesh.vertices.size());
        mesh.vertices.push_back(verts[v].getVector3fMap());
      }
      f[k] = remap[v];
    }
    mesh.faces.push_back(f);
  }
}

}  // namespace

MeshResult BuildSurfaceMesh(const std::vector<Eigen::Vector3f>& points,
                            const Eigen::Vector3d& axis_point, const Eigen::Vector3d& axis_dir_in,
                            const MeshOptions& o) {
  MeshResult out;
  if (points.size() < 100) {
    out.message = fmt::format("{} points, too few to mesh", points.size());
    return out;
  }
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud =
      internal::VoxelDownsample(internal::ToPcl(points), o.voxel_mm);
  const auto oriented =
      OrientedNormals(cloud, axis_point.cast<float>(), axis_dir_in.normalized().cast<float>(), o);
  pcl::Poisson<pcl::PointNormal> poisson;
  poisson.setDepth(o.poisson_depth);
  poisson.setSamplesPerNode(o.samples_per_node);
  poisson.setPointWeight(o.point_weight);
  poisson.setThreads(o.threads);
  poisson.setManifold(false);  // the manifold polygon pass only prints warnings for triangles
  poisson.setInputCloud(oriented);
  pcl::PointCloud<pcl::PointNormal> verts;
  std::vector<pcl::Vertices> polys;
  {
    QuietStdout quiet;
    poisson.reconstruct(verts, polys);
  }
  out.faces_before_trim = polys.size();
  if (verts.empty() || polys.empty()) {
    out.message = "Poisson reconstruction returned an empty mesh";
    return out;
  }
  KeepTrimmedFaces(cloud, verts, polys, o, out.mesh);
  if (o.min_fragment_fraction > 0.) {
    std::tie(out.fragments_removed, out.fragment_faces_removed) =
        RemoveSmallFragments(out.mesh, o.min_fragment_fraction);
  }
  out.ok = !out.mesh.faces.empty();
  out.message = out.ok
                    ? fmt::format("{} faces kept of {} ({} small fragments with {} faces removed)",
                                  out.mesh.faces.size(), out.faces_before_trim,
                                  out.fragments_removed, out.fragment_faces_removed)
                    : "every Poisson face was farther than the trim distance from the points";
  return out;
}

std::pair<std::size_t, std::size_t> RemoveSmallFragments(TriangleMesh& mesh, double fraction) {
  const std::size_t nv = mesh.vertices.size();
  std::vector<int> parent(nv);
  for (std::size_t i = 0; i < nv; ++i) parent[i] = static_cast<int>(i);
  auto find = [&](int v) {
    while (parent[v] != v) {
      parent[v] = parent[parent[v]];
      v = parent[v];
    }
    return v;
  };
  for (const Eigen::Vector3i& f : mesh.faces) {
    for (int k = 1; k < 3; ++k) {
      const int a = find(f[0]), b = find(f[k]);
      if (a != b) parent[b] = a;
    }
  }
  std::vector<std::size_t> faces_of(nv, 0);
  for (const Eigen::Vector3i& f : mesh.faces) ++faces_of[find(f[0])];
  std::size_t largest = 0, pieces = 0;
  for (std::size_t c : faces_of) {
    largest = std::max(largest, c);
    pieces += c > 0;
  }
  const double limit = fraction * static_cast<double>(largest);
  std::size_t kept_pieces = 0;
  for (std::size_t c : faces_of) kept_pieces += c > 0 && static_cast<double>(c) >= limit;
  if (kept_pieces == pieces) return {0, 0};
  TriangleMesh out;
  std::vector<int> remap(nv, -1);
  const bool dev = mesh.deviation_mm.size() == nv;
  std::size_t removed_faces = 0;
  for (const Eigen::Vector3i& f : mesh.faces) {
    if (static_cast<double>(faces_of[find(f[0])]) < limit) {
      ++removed_faces;
      continue;
    }
    Eigen::Vector3i g;
    for (int k = 0; k < 3; ++k) {
      if (remap[f[k]] < 0) {
        remap[f[k]] = static_cast<int>(out.vertices.size());
        out.vertices.push_back(mesh.vertices[f[k]]);
        if (dev) out.deviation_mm.push_back(mesh.deviation_mm[f[k]]);
      }
      g[k] = remap[f[k]];
    }
    out.faces.push_back(g);
  }
  mesh = std::move(out);
  return {pieces - kept_pieces, removed_faces};
}

void SetRadialDeviation(TriangleMesh& mesh, const Eigen::Vector3d& axis_point,
                        const Eigen::Vector3d& axis_dir, double radius_mm) {
  const Eigen::Vector3d s = axis_dir.normalized();
  mesh.deviation_mm.resize(mesh.vertices.size());
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    Eigen::Vector3d d = mesh.vertices[i].cast<double>() - axis_point;
    d -= d.dot(s) * s;
    mesh.deviation_mm[i] = static_cast<float>(d.norm() - radius_mm);
  }
}

void SavePly(const TriangleMesh& mesh, const std::filesystem::path& file,
             const std::string& comment) {
  WriteAtomically(file, [&](const std::filesystem::path& tmp) {
    errno = 0;
    std::ofstream out(tmp, std::ios::binary);
    out << "ply\nformat binary_little_endian 1.0\n";
    if (!comment.empty()) out << "comment " << comment << "\n";
    out << "element vertex " << mesh.vertices.size()
        << "\nproperty float x\nproperty float y\nproperty float z\nproperty float deviation\n"
        << "element face " << mesh.faces.size()
        << "\nproperty list uchar int vertex_indices\nend_header\n";
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
      const float v[4] = {mesh.vertices[i].x(), mesh.vertices[i].y(), mesh.vertices[i].z(),
                          i < mesh.deviation_mm.size() ? mesh.deviation_mm[i] : 0.f};
      out.write(reinterpret_cast<const char*>(v), sizeof v);
    }
    for (const Eigen::Vector3i& f : mesh.faces) {
      const unsigned char n = 3;
      out.write(reinterpret_cast<const char*>(&n), 1);
      out.write(reinterpret_cast<const char*>(f.data()), 3 * sizeof(int));
    }
    out.close();
    if (!out) throw Error(WriteFailure(file));
  });
}

TriangleMesh LoadPly(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file, "", "cannot open");
  std::string line;
  std::size_t nv = 0, nf = 0;
  int vertex_props = 0;
  bool in_vertex = false;
  bool header_done = false;
  while (std::getline(in, line)) {
    if (line == "end_header") {
      header_done = true;
      break;
    }
    std::istringstream ls(line);
    std::string w, kind;
    ls >> w;
    if (w == "format" && (ls >> kind, kind != "binary_little_endian")) {
      throw InputError(file, "", "expected a binary_little_endian PLY written by TubeScope");
    }
    if (w == "element") {
      ls >> kind;
      in_vertex = kind == "vertex";
      (in_vertex ? nv : nf) = 0;
      ls >> (in_vertex ? nv : nf);
    }
    if (w == "property" && in_vertex) ++vertex_props;
  }
  if (!header_done) throw InputError(file, "", "expected a PLY header ending in end_header");
  if (vertex_props != 4) {
    throw InputError(file, "", "expected vertex properties x, y, z, deviation");
  }
  // Every count against the bytes that follow the header, before anything is allocated.
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(file, ec);
  const std::streamoff at = in.tellg();
  const std::uintmax_t left = ec || at < 0 ? 0 : size - static_cast<std::uintmax_t>(at);
  if (nv > left / 16 || nf > left / 13 || nv * 16 + nf * 13 > left) {
    throw InputError(file, "",
                     fmt::format("the header promises {} vertices and {} faces ({} bytes), the "
                                 "file has {} after the header",
                                 nv, nf, nv * 16 + nf * 13, left));
  }
  TriangleMesh m;
  m.vertices.resize(nv);
  m.deviation_mm.resize(nv);
  for (std::size_t i = 0; i < nv; ++i) {
    float v[4];
    in.read(reinterpret_cast<char*>(v), sizeof v);
    m.vertices[i] = {v[0], v[1], v[2]};
    m.deviation_mm[i] = v[3];
  }
  m.faces.resize(nf);
  for (std::size_t i = 0; i < nf; ++i) {
    unsigned char n = 0;
    in.read(reinterpret_cast<char*>(&n), 1);
    if (n != 3) throw InputError(file, "", fmt::format("face {} is not a triangle", i));
    in.read(reinterpret_cast<char*>(m.faces[i].data()), 3 * sizeof(int));
  }
  if (!in) throw InputError(file, "", "file ends early");
  for (const auto& f : m.faces) {
    if ((f.array() < 0).any() || (f.array() >= static_cast<int>(nv)).any()) {
      throw InputError(file, "", "face with a vertex index out of range");
    }
  }
  return m;
}

}  // namespace tubescope
