// `tubescope register-views` (seed 001): a model from several views of one object,
// each an organized coloured cloud (.pcd/.ply with rgb): features, reciprocal matching and
// RANSAC per neighbouring pair, chained poses, LUM / ELCH loop closure.
#include <CLI/CLI.hpp>

#include <array>
#include <cstdio>
#include <sstream>

#include <fmt/core.h>

#include "analysis/cloud/cloud_io.h"
#include "app/commands.h"
#include "app/number_list.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"
#include "registration/view_registration.h"
#include "reports/cloud_render.h"
#include "reports/display.h"
#include "reports/radial_map_render.h"

namespace tubescope::app {
namespace {

Board ParseBoardSpec(const std::string& s) {
  const auto colon = s.find(':');
  const std::string type = s.substr(0, colon);
  Board b;
  if (type == "dual_circles") {
    b.type = BoardType::kDualCircles;
  } else if (type == "circles_asymmetric") {
    b.type = BoardType::kCirclesAsymmetric;
  } else if (type == "chessboard") {
    b.type = BoardType::kChessboard;
  } else {
    throw Error("--board '" + s +
                "': expected TYPE:COLS,ROWS,SQUARE_MM[,GAP_MM] with TYPE "
                "dual_circles, circles_asymmetric or chessboard");
  }
  const std::vector<double> v =
      ParseNumberList(colon == std::string::npos ? "" : s.substr(colon + 1), 0, "--board");
  if (v.size() < 3 || v.size() > 4 || v[0] < 1 || v[1] < 1 || v[2] <= 0) {
    throw Error("--board '" + s + "': expected TYPE:COLS,ROWS,SQUARE_MM[,GAP_MM]");
  }
  b.cols = static_cast<int>(v[0]);
  b.rows = static_cast<int>(v[1]);
  b.square_mm = v[2];
  if (v.size() == 4) b.gap_mm = v[3];
  return b;
}

struct RegisterViewsArgs {
  std::vector<std::string> views;
  std::string features = "sift", loop = "lum", out, board, box;
  double scale = 1., ransac_mm = 5.;
  bool open = false;
  int iterations = 20;
};

// The views as read (InputError naming one that is not an organized cloud with colour), the
// files beside them.
std::vector<ViewImage> ReadViews(const RegisterViewsArgs& a, std::vector<CloudFile>& files) {
  std::vector<ViewImage> views;
  for (const std::string& f : a.views) {
    CloudFile c = ReadCloudFile(f, a.scale);
    if (c.xyz.empty() || c.bgr.empty()) {
      throw InputError(f, "",
                       fmt::format("a view must be an organized cloud with colour (width x "
                                   "height with rgb); this one is {} x {}{}",
                                   c.width, c.height, c.colours.empty() ? " without rgb" : ""));
    }
    views.push_back({std::filesystem::path(f).filename().string(), c.bgr, c.xyz});
    files.push_back(std::move(c));
    std::printf("view %zu: %s, %zu points\n", views.size() - 1, f.c_str(),
                files.back().points.size());
  }
  return views;
}

ViewRegistrationOptions ViewRegistrationOptionsOf(const RegisterViewsArgs& a) {
  ViewRegistrationOptions o;
  o.features.kind = ParseFeatureKind(a.features);
  o.ransac_threshold_mm = a.ransac_mm;
  o.closed_loop = !a.open;
  o.refine = a.loop != "none";
  if (o.refine) o.loop.method = ParseLoopMethod(a.loop);
  o.loop.max_iterations = a.iterations;
  if (!a.board.empty()) o.board = ParseBoardSpec(a.board);
  if (!a.box.empty()) {
    if (!o.board) throw Error("--box is given in the board frame: it needs --board");
    const std::vector<double> b = ParseNumberList(a.box, 6, "--box");
    o.object_box = std::pair{Eigen::Vector3f(b[0], b[1], b[2]), Eigen::Vector3f(b[3], b[4], b[5])};
  }
  return o;
}

// Each view's board pose and each link's matches, printed; the links in links.csv.
void WriteLinks(const ViewRegistration& r, const std::filesystem::path& out) {
  for (std::size_t v = 0; v < r.boards.size(); ++v) {
    const BoardInView& b = r.boards[v];
    if (b.ok) {
      std::printf("view %zu: board pose from %d points (fit RMS %.3f mm)\n", v, b.points, b.rms_mm);
    } else {
      std::printf("view %zu: no board (%s); pose chained from view %zu\n", v, b.message.c_str(),
                  v == 0 ? 0 : v - 1);
    }
  }
  std::string csv = "from,to,matches,inliers,inlier_rms_mm\n";
  for (const ViewLinkStats& l : r.links) {
    csv += fmt::format("{},{},{},{},{:.4f}\n", l.from, l.to, l.matches, l.inliers, l.inlier_rms_mm);
    std::printf("link %d -> %d: %d reciprocal matches, %d RANSAC inliers, RMS %.3f mm\n", l.from,
                l.to, l.matches, l.inliers, l.inlier_rms_mm);
  }
  WriteTextAtomically(out / "links.csv", csv);
}

// The poses (poses.txt), the merged model (model.pcd) and, with a display, its rendering.
void WriteModel(const RegisterViewsArgs& a, const ViewRegistration& r,
                const std::vector<ViewImage>& views, const std::vector<CloudFile>& files,
                const std::filesystem::path& out) {
  std::ostringstream poses;
  poses << "# TubeScope register-views: view -> view 0 (model frame), " << a.loop
        << fmt::format("; match RMS chained {:.4f} mm, refined {:.4f} mm\n", r.match_rms_chained_mm,
                       r.match_rms_mm);
  CloudFile model;
  std::vector<CloudLayer> layers;
  const std::array<std::array<unsigned char, 3>, 6> palette = {{{30, 100, 220},
                                                                {230, 120, 20},
                                                                {40, 160, 60},
                                                                {200, 40, 40},
                                                                {140, 80, 200},
                                                                {120, 120, 120}}};
  for (std::size_t v = 0; v < views.size(); ++v) {
    poses << "# " << views[v].name << "\n"
          << r.T_model_view[v].matrix().format(Eigen::IOFormat(10)) << "\n";
    const Cloud moved = Transformed(files[v].points, r.T_model_view[v]);
    model.points.insert(model.points.end(), moved.begin(), moved.end());
    model.colours.insert(model.colours.end(), files[v].colours.begin(), files[v].colours.end());
    const auto& c = palette[v % palette.size()];
    layers.push_back({moved, {c[0], c[1], c[2]}, views[v].name});
  }
  WriteTextAtomically(out / "poses.txt", poses.str());
  WriteCloudFile(out / "model.pcd", model);
  std::printf("match RMS: chained %.3f mm, after %s %.3f mm\n", r.match_rms_chained_mm,
              a.loop.c_str(), r.match_rms_mm);
  if (HaveDisplay()) {
    WritePng(out / "model.png", RenderClouds(layers));
  } else {
    std::printf("no X display: model.png not rendered (run under xvfb-run)\n");
  }
}

int RunRegisterViews(const RegisterViewsArgs& a) {
  if (a.views.size() < 2) throw Error("register-views: give at least 2 --view files");
  std::vector<CloudFile> files;
  const std::vector<ViewImage> views = ReadViews(a, files);
  const ViewRegistration r = RegisterViews(views, ViewRegistrationOptionsOf(a));
  std::filesystem::create_directories(a.out);
  const std::filesystem::path out(a.out);
  WriteLinks(r, out);
  WriteModel(a, r, views, files, out);
  std::printf("wrote %s\n", a.out.c_str());
  return 0;
}

void AddRegisterViewsOptions(CLI::App& cmd, RegisterViewsArgs& a) {
  cmd.add_option("--view", a.views,
                 "A view: organized .pcd/.ply with rgb (give 2 or more, in order around the "
                 "object)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd.add_option("--features", a.features, "sift or orb")->check(CLI::IsMember({"sift", "orb"}));
  cmd.add_option("--loop", a.loop, "Global refinement: lum, elch or none")
      ->check(CLI::IsMember({"lum", "elch", "none"}));
  cmd.add_flag("--open", a.open, "The views do not close a loop (no last -> first link)");
  cmd.add_option("--ransac-mm", a.ransac_mm, "RANSAC inlier distance (mm)");
  cmd.add_option("--iterations", a.iterations, "LUM iterations at most");
  cmd.add_option("--scale", a.scale, "Multiply coordinates (e.g. 1000 for metres)");
  cmd.add_option("--board", a.board,
                 "A board seen in the views, TYPE:COLS,ROWS,SQUARE_MM[,GAP_MM] (TYPE "
                 "dual_circles, circles_asymmetric or chessboard): each view's initial pose is "
                 "the board's (from its points' 3D positions); the model frame is the board's");
  cmd.add_option("--box", a.box,
                 "With --board: the object's box in the board frame, xmin,ymin,zmin,xmax,ymax,"
                 "zmax (mm): only matches and model points inside it are kept");
  cmd.add_option("--out", a.out, "Output folder")->required();
}

}  // namespace

void RegisterRegisterViews(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "register-views",
      "Build one model from several views of an object (organized coloured clouds, e.g. a "
      "turntable series): SIFT/ORB matches between neighbouring views, RANSAC, chained poses, "
      "then LUM (or ELCH) loop closure; writes the poses, the link table and the merged model "
      "(docs/registration.md)");
  auto a = std::make_shared<RegisterViewsArgs>();
  AddRegisterViewsOptions(*cmd, *a);
  cmd->callback([&action, a] { action = [a] { return RunRegisterViews(*a); }; });
}

}  // namespace tubescope::app
