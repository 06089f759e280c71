// `tubescope register`: a scan aligned to a design (PCF piping file or a nominal
// cylinder) by ICP, with the 125-region error table and a rendering.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include <fmt/core.h>

#include "analysis/cloud/cloud_io.h"
#include "analysis/surface/surface_mesh.h"
#include "app/commands.h"
#include "app/number_list.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"
#include "registration/icp.h"
#include "registration/pcf.h"
#include "registration/solid_model.h"
#include "reports/cloud_render.h"
#include "reports/display.h"
#include "reports/radial_map_render.h"

namespace tubescope::app {
namespace {

bool IsCloudFile(const std::string& f) {
  const std::string ext = std::filesystem::path(f).extension().string();
  return ext == ".ply" || ext == ".pcd";
}

struct RegisterArgs {
  std::string scan, design, icp = "point-to-plane", init, roi, out, solid;
  double spacing = 10., downsample = 0., max_distance = 100., scan_scale = 1., design_scale = 1.,
         edges = 0., colour_weight = 20.;
  int divisions = 5, iterations = 100;
};

// The scan as read (scaled), reduced to its depth edges and cropped to the ROI when asked; its
// colours beside it (none after --edges).
struct ScanPoints {
  Cloud points;
  Colours colours;
  std::size_t loaded = 0;
};

// InputError naming `file` where a cloud has fewer points than ICP needs.
void ExpectIcpPoints(const std::string& file, std::size_t points, const std::string& which) {
  if (points >= 10) return;
  throw InputError(file, "",
                   fmt::format("{} has {} points{}; ICP needs at least 10", which, points,
                               points == 0 ? " (an empty cloud)" : ""));
}

ScanPoints ReadScan(const RegisterArgs& a) {
  const CloudFile file = ReadCloudFile(a.scan, a.scan_scale);
  ScanPoints s{file.points, file.colours, file.points.size()};
  if (a.edges > 0.) {
    if (file.xyz.empty()) {
      throw InputError(a.scan, "",
                       fmt::format("--edges needs an organized cloud (width x height); this "
                                   "one is {} x {}",
                                   file.width, file.height));
    }
    s.points = DepthEdges(file.xyz, a.edges);
    s.colours.clear();
    std::printf("edges (depth jump > %g mm): %zu of %zu points kept\n", a.edges, s.points.size(),
                s.loaded);
  }
  if (!a.roi.empty()) {
    const auto b = ParseNumberList(a.roi, 6, "--roi");
    const Eigen::Vector3f lo(b[0], b[1], b[2]), hi(b[3], b[4], b[5]);
    s.points = CropBox(s.points, lo, hi, &s.colours);
    std::printf("ROI: %zu points inside\n", s.points.size());
  }
return s;
}

// --solid: the scan against a solid of known size, written to solid.txt.
void MeasureAgainstSolid(const RegisterArgs& a, const Cloud& scan,
                         const std::filesystem::path& out) {
  const Solid solid = ParseSolid(a.solid);
  const SolidEvaluation ev = EvaluateAgainstSolid(scan, solid);
  std::ostringstream text;
  text << fmt::format(
              "# TubeScope register --solid: {} points against {}\nrmse_mm {:.4f}\nmax_mm "
              "{:.4f}\nmean_mm {:.4f}\n# T_solid_scan\n",
              ev.points, ToString(solid), ev.rmse_mm, ev.max_mm, ev.mean_mm)
       << ev.T_solid_model.matrix().format(Eigen::IOFormat(10)) << "\n";
  WriteTextAtomically(out / "solid.txt", text.str());
  std::printf("solid %s: RMSE %.3f mm, max %.3f mm over %zu points\n", ToString(solid).c_str(),
              ev.rmse_mm, ev.max_mm, ev.points);
}

// The design as points: a nominal cylinder, a reference cloud (with its colours) or a PCF
// file's components sampled (the unknown ones counted and skipped).
DesignCloud ReadDesign(const RegisterArgs& a, Colours& colours) {
  if (a.design.rfind("cylinder:", 0) == 0) {
    const auto v = ParseNumberList(a.design.substr(9), 2, "--design cylinder:D,H");
    return SampleCylinder(v[0], v[1], {a.spacing});
  }
  if (IsCloudFile(a.design)) {
    const CloudFile ref = ReadCloudFile(a.design, a.design_scale);
    ExpectIcpPoints(a.design, ref.points.size(), "the design cloud");
    colours = ref.colours;
    DesignCloud design;
    design.points = ref.points;
    return design;
  }
  const PcfFile pcf = ReadPcf(a.design);
  if (!pcf.skipped.empty()) {
    std::map<std::string, int> unknown;
    for (const PcfSkipped& s : pcf.skipped) ++unknown[s.type];
    std::string list;
    for (const auto& [type, n] : unknown) {
      list += fmt::format("{}{} x{}", list.empty() ? "" : ", ", type, n);
    }
    std::printf("%s: %zu unknown components skipped (%s; first at line %d)\n", a.design.c_str(),
                pcf.skipped.size(), list.c_str(), pcf.skipped.front().line);
  }
  return SampleDesign(pcf, {a.spacing});
}

IcpOptions IcpOptionsOf(const RegisterArgs& a) {
  IcpOptions o;
  o.flavour = ParseIcpFlavour(a.icp);
  o.max_correspondence_mm = a.max_distance;
  o.max_iterations = a.iterations;
  o.downsample_mm = a.downsample;
  o.colour_weight_mm = a.colour_weight;
  return o;
}

// The alignment's files: the design in the scan's frame, the transforms, the region errors and
// (with a display) a rendering of both clouds.
void WriteRegistration(const RegisterArgs& a, const IcpOptions& o, const IcpResult& r,
                       const Cloud& scan, const Cloud& design, const std::filesystem::path& out) {
  const Eigen::Isometry3d T_scan_design = r.T_design_scan.inverse();
  const Cloud aligned_design = Transformed(design, T_scan_design);
  const RegionEvaluation ev =
      EvaluateRegions(Transformed(scan, r.T_design_scan), design, a.divisions);
  TriangleMesh m;
  m.vertices = aligned_design;
  SavePly(m, out / "design_aligned.ply", "TubeScope register: design in the scan's frame (mm)");
  std::ostringstream t;
  t << "# TubeScope register: " << ToString(o.flavour) << ", converged " << (r.ok ? "yes" : "no")
    << fmt::format(", {} iterations, RMSE {:.4f} mm\n", r.iterations, r.rmse_mm)
    << "# T_design_scan (maps scan points onto the design)\n"
    << r.T_design_scan.matrix().format(Eigen::IOFormat(10)) << "\n# T_scan_design\n"
    << T_scan_design.matrix().format(Eigen::IOFormat(10)) << "\n";
  WriteTextAtomically(out / "transform.txt", t.str());
  WriteTextAtomically(out / "regions.csv", RegionsCsv(ev));
  std::printf(
      "ICP %s: %s after %d iterations in %.2f s, RMSE %.3f mm\nregions: %zu compared, %d "
      "skipped; mean |error| X %.3f Y %.3f Z %.3f mm, mean distance %.3f mm\n",
      ToString(o.flavour).c_str(), r.ok ? "converged" : "NOT converged", r.iterations, r.seconds,
      r.rmse_mm, ev.regions.size(), ev.skipped, ev.mean_abs_error_mm.x(), ev.mean_abs_error_mm.y(),
      ev.mean_abs_error_mm.z(), ev.mean_distance_mm);
  if (HaveDisplay()) {
    CloudLayer s{scan, {30, 100, 220}, "scan"},
        dl{aligned_design, {230, 120, 20}, "design (aligned)"};
    WritePng(out / "registration.png", RenderClouds({dl, s}));
  } else {
    std::printf("no X display: registration.png not rendered (run under xvfb-run)\n");
  }
}

// `register`: exit 3 when ICP did not converge.
int RunRegister(const RegisterArgs& a) {
  namespace fs = std::filesystem;
  if (a.design.empty() && a.solid.empty()) {
    throw Error("register: give --design (what to align to) and/or --solid");
  }
  const ScanPoints scan = ReadScan(a);
  fs::create_directories(a.out);
  const fs::path out(a.out);
  const auto expect_scan_points = [&] {
    ExpectIcpPoints(a.scan, scan.points.size(),
                    a.edges > 0. || !a.roi.empty() ? "the scan, after --edges / --roi,"
                                                   : "the scan");
  };
  if (!a.solid.empty()) {
    expect_scan_points();
    MeasureAgainstSolid(a, scan.points, out);
  }
  if (a.design.empty()) {
    std::printf("wrote %s\n", a.out.c_str());
    return 0;
  }
  Colours design_rgb;
  const DesignCloud design = ReadDesign(a, design_rgb);
  const Cloud d(design.points.begin(), design.points.end());
  Eigen::Isometry3d init = Eigen::Isometry3d::Identity();
  if (!a.init.empty()) {
    const auto v = ParseNumberList(a.init, 6, "--init");
    init = PoseFromXyzAngles(v[0], v[1], v[2], v[3], v[4], v[5]);
  }
  const IcpOptions o = IcpOptionsOf(a);
  if (NeedsColour(o.flavour) && (scan.colours.empty() || design_rgb.empty())) {
    throw Error(
        fmt::format("--icp {} needs colours in both clouds: the scan {} them, the "
                    "design {} them (a reference cloud with rgb is needed)",
                    ToString(o.flavour), scan.colours.empty() ? "lacks" : "has",
                    design_rgb.empty() ? "lacks" : "has"));
  }
  expect_scan_points();
  std::printf("scan: %zu points loaded, %zu used; design: %zu points\n", scan.loaded,
              scan.points.size(), d.size());
  const IcpResult r = AlignIcp(scan.points, d, init, o, scan.colours, design_rgb);
  WriteRegistration(a, o, r, scan.points, d, out);
  std::printf("wrote %s\n", a.out.c_str());
  return r.ok ? 0 : 3;
}

void AddRegisterOptions(CLI::App& cmd, RegisterArgs& a) {
  std::vector<std::string> flavours;
  for (IcpFlavour f : AllIcpFlavours()) flavours.push_back(ToString(f));
  cmd.add_option("--scan", a.scan, "Scan cloud (.ply or .pcd; colours are read when present)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd.add_option("--design", a.design,
                 "Design: a .pcf file, cylinder:DIAMETER,HEIGHT (mm), or a reference cloud "
                 "(.ply/.pcd)");
  cmd.add_option("--icp", a.icp,
                 "ICP flavour: point-to-point, point-to-plane, generalized, colour, "
                 "colour+normals (the colour ones need colours in scan and design)")
      ->check(CLI::IsMember(flavours));
  cmd.add_option("--init", a.init,
                 "Initial guess scan -> design: x,y,z (mm),rx,ry,rz (degrees, X then Y then Z)");
  cmd.add_option("--roi", a.roi, "Crop the scan to the box xmin,ymin,zmin,xmax,ymax,zmax (mm)");
  cmd.add_option("--edges", a.edges,
                 "Keep only the scan's depth edges: points whose depth differs from a 3x3 "
                 "neighbour by more than this (mm; 200 in seed 000); needs an organized scan")
      ->check(CLI::PositiveNumber);
  cmd.add_option("--spacing", a.spacing, "Design cloud sample spacing (mm)");
  cmd.add_option("--downsample", a.downsample, "Voxel size for both clouds before ICP (mm)");
  cmd.add_option("--max-distance", a.max_distance, "ICP correspondence distance (mm)");
  cmd.add_option("--iterations", a.iterations, "ICP iterations at most");
  cmd.add_option("--colour-weight", a.colour_weight,
                 "Colour flavours: mm of distance per unit of colour difference");
  cmd.add_option("--scan-scale", a.scan_scale, "Multiply scan coordinates (e.g. 1000 for m)");
  cmd.add_option("--design-scale", a.design_scale,
                 "Multiply a reference cloud's coordinates (e.g. 1000 for m)");
  cmd.add_option("--regions", a.divisions, "Regions per axis of the design's box (5 = 125)");
  cmd.add_option("--solid", a.solid,
                 "Also (or only, without --design) measure the scan against a solid of known "
                 "size, box:X,Y,Z or cylinder:D,H (mm): RMSE and max distance from its surface "
                 "(seed 001 Table 4)");
  cmd.add_option("--out", a.out, "Output folder")->required();
}

}  // namespace

void RegisterRegister(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "register",
      "Align a scan (.ply/.pcd) to a design (a PCF piping file, cylinder:D,H or a reference "
      "cloud) by ICP; writes the aligned design, the transform, the 125-region error table and "
      "a rendering; --solid measures a model against a box or cylinder of known size "
      "(docs/registration.md)");
  auto a = std::make_shared<RegisterArgs>();
  AddRegisterOptions(*cmd, *a);
  cmd->callback([&action, a] { action = [a] { return RunRegister(*a); }; });
}

}  // namespace tubescope::app
