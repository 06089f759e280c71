#include "app/console/go_no_go.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <system_error>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "calibration/calibration_store.h"
#include "calibration/record_calibration.h"
#include "core/database/database.h"
#include "core/record/test_record.h"
#include "core/util/checksum.h"

namespace tubescope::console {
namespace fs = std::filesystem;
namespace {

GoNoGoItem Item(std::string name, Light light, std::string reason) {
  return {std::move(name), light, std::move(reason)};
}

cv::Mat To8Bit(const cv::Mat& image) {
  if (image.depth() == CV_8U) return image;
  cv::Mat out;
  image.convertTo(out, CV_8U, 255. / 65535.);
  return out;
}

GoNoGoItem CalibrationItem(const fs::path& record_dir, std::optional<CalibrationRow>* row) {
  const fs::path yaml = record_dir / "results" / "calibration.yaml";
  if (!fs::exists(yaml)) {
    return Item("calibration", Light::kRed,
                "no results/calibration.yaml: run `tubescope calibrate` (shots could be taken, "
                "not measured)");
  }
  const fs::path db_file = record_dir / "results" / "tubescope.db";
  if (fs::exists(db_file)) {
    auto db = Database::Open(db_file);
    *row = CalibrationStore(*db).CalibrationWithYaml(FileChecksum(yaml));
  }
  if (!*row) {
    return Item("calibration", Light::kAmber,
                "calibration.yaml present, but no `tubescope calibrate` run of it in the "
                "database: its verdict is unknown");
  }
  const Verdict v = (*row)->verdict;
  return Item("calibration", v == Verdict::kGood ? Light::kGreen
                             : v == Verdict::kMarginal ? Light::kAmber
                                                       : Light::kRed,
              fmt::format("calibrated {}: verdict {}", (*row)->created_utc, ToString(v)));
}

GoNoGoItem WorldBoardItem(const std::optional<CalibrationRow>& row) {
  if (!row) return Item("world board", Light::kAmber, "no calibration quality recorded");
  const QualityThresholds limits;
  double worst = 0.;
  std::string pair;
  try {
    const auto j = nlohmann::json::parse(row->quality_json);
    for (const auto& p : j.value("pairs", nlohmann::json::array())) {
      const double r = p.value("world_residual_rms_mm", 0.);
      if (r >= worst) worst = r, pair = p.value("id", "");
    }
  } catch (const std::exception& e) {
    return Item("world board", Light::kAmber, std::string("quality unreadable: ") + e.what());
  }
  const Light l = worst <= limits.world_residual_good_mm       ? Light::kGreen
                  : worst <= limits.world_residual_marginal_mm ? Light::kAmber
                                                               : Light::kRed;
  return Item("world board", l,
              fmt::format("residual RMS {:.2f} mm (pair {}; good <= {:g}, marginal <= {:g})",
                          worst, pair, limits.world_residual_good_mm,
                          limits.world_residual_marginal_mm));
}

GoNoGoItem CamerasItem(const Rig& rig, const GoNoGoInputs& in) {
  std::string missing;
  for (const Camera& c : rig.cameras) {
    bool found = true;
    if (in.discovered) {
      found = std::any_of(in.discovered->begin(), in.discovered->end(),
                          [&](const CameraInfo& i) { return i.serial == c.serial; });
    }
    if (!found) {
      missing += fmt::format("{}{} (serial {}) not found", missing.empty() ? "" : "; ", c.id,
                             c.serial);
    } else if (in.shot && in.shot->failures.count(c.id)) {
      missing += fmt::format("{}{}: {}", missing.empty() ? "" : "; ", c.id,
                             in.shot->failures.at(c.id));
    }
  }
  if (!missing.empty()) return Item("cameras", Light::kRed, missing);
  return Item("cameras", in.discovered ? Light::kGreen : Light::kAmber,
              in.discovered ? fmt::format("all {} found by serial", rig.cameras.size())
                            : "not discovered here (another process acquires)");
}

std::vector<GoNoGoItem> ImageItems(const Rig& rig, const TestShot& shot, const GoNoGoThresholds& t) {
  Light exposure = Light::kGreen, focus = Light::kGreen;
  std::string ex, fo;
  for (const Camera& c : rig.cameras) {
    const auto it = shot.images.find(c.id);
    if (it == shot.images.end()) continue;
    const ImageFigures f = MeasureImage(it->second);
    Light le = f.saturated_share > t.saturated_red ? Light::kRed
               : f.saturated_share > t.saturated_amber || f.mean < t.dark_mean ? Light::kAmber
                                                                             : Light::kGreen;
    exposure = std::max(exposure, le);
    ex += fmt::format("{}{} {:.2f} % saturated, mean {:.0f}", ex.empty() ? "" : "; ", c.id,
                      100. * f.saturated_share, f.mean);
    if (f.focus < t.focus_amber) focus = Light::kAmber;
    fo += fmt::format("{}{} {:.0f}", fo.empty() ? "" : "; ", c.id, f.focus);
  }
  if (ex.empty()) {
    return {Item("exposure", Light::kRed, "no image"), Item("focus", Light::kRed, "no image")};
  }
  return {Item("exposure", exposure, ex),
          Item("focus", focus, fo + fmt::format(" (Laplacian variance; amber below {:g})",
                                                t.focus_amber))};
}

GoNoGoItem SkewItem(const Rig& rig, const TestShot& shot) {
  const double tol = rig.acquisition.skew_tolerance_ms;
  if (shot.images.size() < 2) return Item("sync skew", Light::kRed, "fewer than two images");
  return Item("sync skew",
              shot.skew_ms > tol         ? Light::kRed
              : shot.skew_ms > 0.5 * tol ? Light::kAmber
                                         : Light::kGreen,
              fmt::format("{:.1f} ms across {} cameras (tolerance {:g} ms)", shot.skew_ms,
                          shot.images.size(), tol));
}

GoNoGoItem DiskItem(const fs::path& record_dir, const TestShot* shot, int planned,
                    const GoNoGoThresholds& t) {
  // A shot's PNGs (encoded as the recorder writes them) plus ~25 % for meshes and results.
  double per_shot = 0.;
  if (shot) {
    for (const auto& [id, image] : shot->images) {
      std::vector<uchar> png;
      cv::imencode(".png", image, png);
      per_shot += static_cast<double>(png.size());
    }
  }
  std::error_code ec;
  const fs::space_info space = fs::space(record_dir, ec);
  if (ec) return Item("disk space", Light::kRed, record_dir.string() + ": " + ec.message());
  const double need = 1.25 * per_shot * planned, have = static_cast<double>(space.available);
  const std::string why = fmt::format("{:.1f} GB free, {} planned shots need ~{:.2f} GB",
                                      have / 1e9, planned, need / 1e9);
  return Item("disk space", have < need               ? Light::kRed
                            : have < t.disk_margin * need ? Light::kAmber
                                                          : Light::kGreen,
              per_shot > 0. ? why : fmt::format("{:.1f} GB free (no shot to size)", have / 1e9));
}

}  // namespace

std::string ToString(Light l) {
  return l == Light::kGreen ? "green" : l == Light::kAmber ? "amber" : "red";
}

ImageFigures MeasureImage(const cv::Mat& image) {
  ImageFigures f;
  if (image.empty()) return f;
  const double max = image.depth() == CV_16U ? 65535. : 255.;
  cv::Mat grey = image.channels() == 1 ? image : cv::Mat();
  if (grey.empty()) cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  f.saturated_share = static_cast<double>(cv::countNonZero(grey >= max)) / grey.total();
  const cv::Mat g8 = To8Bit(grey);
  f.mean = cv::mean(g8)[0];
  cv::Mat lap;
  cv::Laplacian(g8, lap, CV_32F);
  cv::Scalar mu, sigma;
  cv::meanStdDev(lap, mu, sigma);
  f.focus = sigma[0] * sigma[0];
  return f;
}

cv::Mat SaturationOverlay(const cv::Mat& image, int max_width) {
  if (image.empty()) return {};
  const double max = image.depth() == CV_16U ? 65535. : 255.;
  cv::Mat grey = image;
  if (grey.channels() != 1) cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  const double scale = std::min(1., static_cast<double>(max_width) / grey.cols);
  cv::Mat small, mask;
  cv::resize(grey, small, cv::Size(), scale, scale, cv::INTER_AREA);
  // The mask from the full image (a lone saturated pixel still shows after downscaling).
  cv::resize(grey >= max, mask, small.size(), 0, 0, cv::INTER_AREA);
  cv::Mat bgr;
  cv::cvtColor(To8Bit(small), bgr, cv::COLOR_GRAY2BGR);
  bgr.setTo(cv::Scalar(0, 0, 255), mask > 0);
  return bgr;
}

std::vector<GoNoGoItem> EvaluateGoNoGo(const fs::path& record_dir, const Rig& rig,
                                       const GoNoGoInputs& in, const GoNoGoThresholds& t) {
  std::vector<GoNoGoItem> items;
  std::optional<CalibrationRow> calibration;
  items.push_back(CalibrationItem(record_dir, &calibration));
  items.push_back(CamerasItem(rig, in));
  if (in.shot) {
    for (GoNoGoItem& i : ImageItems(rig, *in.shot, t)) items.push_back(std::move(i));
    items.push_back(SkewItem(rig, *in.shot));
  } else {
    for (const char* name : {"exposure", "focus", "sync skew"}) {
      items.push_back(Item(name, Light::kAmber, "no shot yet"));
    }
  }
  items.push_back(DiskItem(record_dir, in.shot ? &*in.shot : nullptr, in.planned_shots, t));
  items.push_back(WorldBoardItem(calibration));
  return items;
}

bool StartAllowed(const std::vector<GoNoGoItem>& items) {
  return std::none_of(items.begin(), items.end(),
                      [](const GoNoGoItem& i) { return i.light == Light::kRed; });
}

}  // namespace tubescope::console
