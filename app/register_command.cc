// `tubescope register` (issue 8): a scan aligned to a design (PCF piping file or a nominal
// cylinder) by ICP, with the 125-region error table and a rendering.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <fstream>
#include <sstream>

#include <fmt/core.h>

#include "analysis/cloud_io.h"
#include "analysis/registration/icp.h"
#include "analysis/registration/pcf.h"
#include "analysis/surface_mesh.h"
#include "app/commands.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "reports/cloud_render.h"
#include "reports/display.h"
#include "reports/radial_map.h"

namespace tubescope::app {
namespace {

std::vector<double> Numbers(const std::string& s, std::size_t n, const std::string& option) {
  std::vector<double> v;
  std::stringstream ss(s);
  std::string part;
  while (std::getline(ss, part, ',')) {
    try {
      v.push_back(std::stod(part));
    } catch (const std::exception&) {
      throw Error(option + ": expected " + std::to_string(n) + " comma-separated numbers, got '" +
                  s + "'");
    }
  }
  if (v.size() != n) {
    throw Error(option + ": expected " + std::to_string(n) + " comma-separated numbers, got '" + s +
                "'");
  }
  return v;
}

}  // namespace

void RegisterRegister(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "register",
      "Align a scan (.ply/.pcd) to a design (a PCF piping file or cylinder:D,H) by ICP; writes "
      "the aligned design, the transform, the 125-region error table and a rendering "
      "(docs/registration.md)");
  struct Args {
    std::string scan, design, icp = "point-to-plane", init, roi, out;
    double spacing = 10., downsample = 0., max_distance = 100., scan_scale = 1.;
    int divisions = 5, iterations = 100;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("--scan", a->scan, "Scan cloud (.ply or .pcd)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--design", a->design, "Design: a .pcf file, or cylinder:DIAMETER,HEIGHT (mm)")
      ->required();
  cmd->add_option("--icp", a->icp, "ICP flavour: point-to-point, point-to-plane, generalized")
      ->check(CLI::IsMember({"point-to-point", "point-to-plane", "generalized"}));
  cmd->add_option("--init", a->init,
                  "Initial guess scan -> design: x,y,z (mm),rx,ry,rz (degrees, X then Y then Z)");
  cmd->add_option("--roi", a->roi, "Crop the scan to the box xmin,ymin,zmin,xmax,ymax,zmax (mm)");
  cmd->add_option("--spacing", a->spacing, "Design cloud sample spacing (mm)");
  cmd->add_option("--downsample", a->downsample, "Voxel size for both clouds before ICP (mm)");
  cmd->add_option("--max-distance", a->max_distance, "ICP correspondence distance (mm)");
  cmd->add_option("--iterations", a->iterations, "ICP iterations at most");
  cmd->add_option("--scan-scale", a->scan_scale, "Multiply scan coordinates (e.g. 1000 for m)");
  cmd->add_option("--regions", a->divisions, "Regions per axis of the design's box (5 = 125)");
  cmd->add_option("--out", a->out, "Output folder")->required();
  cmd->callback([&action, a] {
    action = [a] {
      namespace fs = std::filesystem;
      Cloud scan = LoadCloud(a->scan, a->scan_scale);
      const std::size_t loaded = scan.size();
      if (!a->roi.empty()) {
        const auto b = Numbers(a->roi, 6, "--roi");
        scan = CropBox(scan, Eigen::Vector3f(b[0], b[1], b[2]), Eigen::Vector3f(b[3], b[4], b[5]));
      }
      DesignCloud design;
      if (a->design.rfind("cylinder:", 0) == 0) {
        const auto v = Numbers(a->design.substr(9), 2, "--design cylinder:D,H");
        design = SampleCylinder(v[0], v[1], {a->spacing});
      } else {
        const PcfFile pcf = ReadPcf(a->design);
        for (const PcfSkipped& s : pcf.skipped) {
          std::printf("%s:%d: unknown component %s skipped\n", a->design.c_str(), s.line,
                      s.type.c_str());
        }
        design = SampleDesign(pcf, {a->spacing});
      }
      const Cloud d(design.points.begin(), design.points.end());
      Eigen::Matrix4d init = Eigen::Matrix4d::Identity();
      if (!a->init.empty()) {
        const auto v = Numbers(a->init, 6, "--init");
        init = PoseMatrix(v[0], v[1], v[2], v[3], v[4], v[5]);
      }
      IcpOptions o;
      o.flavour = ParseIcpFlavour(a->icp);
      o.max_correspondence_mm = a->max_distance;
      o.max_iterations = a->iterations;
      o.downsample_mm = a->downsample;
      std::printf("scan: %zu points loaded, %zu after the ROI; design: %zu points\n", loaded,
                  scan.size(), d.size());
      const IcpResult r = AlignIcp(scan, d, init, o);
      const Eigen::Matrix4d T_scan_design = r.T_design_scan.inverse();
      const Cloud aligned_design = Transformed(d, T_scan_design);
      const RegionEvaluation ev =
          EvaluateRegions(Transformed(scan, r.T_design_scan), d, a->divisions);
      fs::create_directories(a->out);
      const fs::path out(a->out);
      TriangleMesh m;
      m.vertices = aligned_design;
      SavePly(m, out / "design_aligned.ply", "TubeScope register: design in the scan's frame (mm)");
      std::ostringstream t;
      t << "# TubeScope register: " << ToString(o.flavour) << ", converged "
        << (r.converged ? "yes" : "no") << fmt::format(", RMSE {:.4f} mm\n", r.rmse_mm)
        << "# T_design_scan (maps scan points onto the design)\n"
        << r.T_design_scan.format(Eigen::IOFormat(10)) << "\n# T_scan_design\n"
        << T_scan_design.format(Eigen::IOFormat(10)) << "\n";
      WriteTextAtomically(out / "transform.txt", t.str());
      WriteTextAtomically(out / "regions.csv", RegionsCsv(ev));
      std::printf(
          "ICP %s: %s in %.2f s, RMSE %.3f mm\nregions: %zu compared, %d skipped; mean |error| X "
          "%.3f Y %.3f Z %.3f mm, mean distance %.3f mm\n",
          ToString(o.flavour).c_str(), r.converged ? "converged" : "NOT converged", r.seconds,
          r.rmse_mm, ev.regions.size(), ev.skipped, ev.mean_abs_error_mm.x(),
          ev.mean_abs_error_mm.y(), ev.mean_abs_error_mm.z(), ev.mean_distance_mm);
      if (HaveDisplay()) {
        CloudLayer s{scan, {30, 100, 220}, "scan"},
            dl{aligned_design, {230, 120, 20}, "design (aligned)"};
        WritePng(out / "registration.png", RenderClouds({dl, s}));
      } else {
        std::printf("no X display: registration.png not rendered (run under xvfb-run)\n");
      }
      std::printf("wrote %s\n", a->out.c_str());
      return r.converged ? 0 : 3;
    };
  });
}

}  // namespace tubescope::app
