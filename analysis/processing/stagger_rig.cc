#include "analysis/processing/stagger_rig.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "analysis/stagger/stagger_correction.h"
#include "calibration/calibration.h"
#include "core/record/test_record.h"
#include "core/util/error.h"
#include "core/util/log.h"
#include "core/util/options.h"

namespace tubescope {
namespace {

constexpr double kSeparationSlackDeg = 10.;
constexpr double kRatioSlack = 1.15;

void Widen(double (&range)[2], double v) {
  range[0] = std::min(range[0], v);
  range[1] = std::max(range[1], v);
}

nlohmann::json Range(const double (&range)[2]) { return {range[0], range[1]}; }

void ReadRange(const nlohmann::json& rig, const char* key, double (&range)[2],
               const std::filesystem::path& file) {
  const auto it = rig.find(key);
  if (it == rig.end() || !it->is_array() || it->size() != 2 || !(*it)[0].is_number() ||
      !(*it)[1].is_number() || (*it)[0].get<double>() > (*it)[1].get<double>()) {
    throw Error(fmt::format("{}: rig.{}: expected [low, high], two numbers, low <= high",
                            file.string(), key));
  }
  range[0] = (*it)[0].get<double>();
  range[1] = (*it)[1].get<double>();
}

std::filesystem::path ProvenanceOf(const std::filesystem::path& model) {
  return std::filesystem::path(model).replace_extension(".json");
}

}  // namespace

StaggerRigGeometry MeasureStaggerRigGeometry(const Rig& rig, const Calibration& calibration) {
  if (rig.pairs.size() != 2) {
    throw Error(fmt::format("the rig has {} pairs; the learned stagger needs 2", rig.pairs.size()));
  }
  const Eigen::Vector3d up = rig.specimen.up_world.normalized();
  const HorizontalBasis b = HorizontalBasisOf(up);
  StaggerRigGeometry g;
  double angle[2];
  for (std::size_t p = 0; p < 2; ++p) {
    Eigen::Vector3d mid = Eigen::Vector3d::Zero();
    for (int index : {rig.pairs[p].left, rig.pairs[p].right}) {
      const std::string& id = rig.cameras.at(index).id;
      const CameraCalibration* c = calibration.Camera(id);
      if (!c) throw Error(fmt::format("camera {} is not in the calibration", id));
      mid += 0.5 * c->T_world_cam.translation();
    }
    Eigen::Vector3d d = mid - rig.specimen.base_point_world;
    d -= d.dot(up) * up;
    angle[p] = std::atan2(d.dot(b.ez), d.dot(b.ex));
    g.distance_mm.push_back(d.norm());
  }
  double sep = std::abs(angle[1] - angle[0]) * 180. / M_PI;
  g.pair_separation_deg = sep > 180. ? 360. - sep : sep;
  g.diameter_mm = rig.specimen.nominal_diameter_mm;
  return g;
}

void StaggerRigEnvelope::Add(const StaggerRigGeometry& g) {
  Widen(separation_deg, g.pair_separation_deg);
  for (double d : g.distance_mm) Widen(distance_mm, d);
  Widen(diameter_mm, g.diameter_mm);
  ++rigs;
}

std::string StaggerRigEnvelope::Outside(const StaggerRigGeometry& g) const {
  std::string out;
  auto clause = [&](const std::string& s) { out += (out.empty() ? "" : "; ") + s; };
  if (g.pair_separation_deg < separation_deg[0] - kSeparationSlackDeg ||
      g.pair_separation_deg > separation_deg[1] + kSeparationSlackDeg) {
    clause(fmt::format("the pairs are {:.0f}° apart around the axis, the model's {:.0f}-{:.0f}°",
                       g.pair_separation_deg, separation_deg[0], separation_deg[1]));
  }
  for (std::size_t p = 0; p < g.distance_mm.size(); ++p) {
    const double d = g.distance_mm[p];
    if (d < distance_mm[0] / kRatioSlack || d > distance_mm[1] * kRatioSlack) {
      clause(fmt::format("pair {} is {:.0f} mm from the axis, the model's {:.0f}-{:.0f} mm", p + 1,
                         d, distance_mm[0], distance_mm[1]));
    }
  }
  if (g.diameter_mm < diameter_mm[0] / kRatioSlack ||
      g.diameter_mm > diameter_mm[1] * kRatioSlack) {
    clause(fmt::format("the tube is {:.0f} mm across, the model's {:.0f}-{:.0f} mm", g.diameter_mm,
                       diameter_mm[0], diameter_mm[1]));
  }
  return out;
}

StaggerRigEnvelope RecordsRigEnvelope(const std::vector<std::string>& record_dirs) {
  StaggerRigEnvelope e;
  for (const std::string& dir : record_dirs) {
    const TestRecord record = TestRecord::Open(dir);
    try {
      e.Add(MeasureStaggerRigGeometry(record.rig(),
                                      Calibration::Load(record.calibration_yaml_path())));
    } catch (const InputError&) {
      throw;
    } catch (const Error& ex) {
      throw Error(fmt::format("{}: {}", dir, ex.what()));
    }
  }
  return e;
}

std::string StaggerRigEnvelopeJson(const StaggerRigEnvelope& e) {
  const nlohmann::json j = {{"rigs", e.rigs},
                            {"pair_separation_deg", Range(e.separation_deg)},
                            {"distance_mm", Range(e.distance_mm)},
                            {"diameter_mm", Range(e.diameter_mm)}};
  return j.dump();
}

std::optional<StaggerRigEnvelope> ReadStaggerRigEnvelope(const std::filesystem::path& model) {
  const std::filesystem::path file = ProvenanceOf(model);
  std::ifstream in(file);
  if (!in) return std::nullopt;
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    throw Error(fmt::format("{}: not a JSON object", file.string()));
  }
  const auto rig = j.find("rig");
  if (rig == j.end()) return std::nullopt;
  if (!rig->is_object()) throw Error(fmt::format("{}: rig: expected an object", file.string()));
  StaggerRigEnvelope e;
  ReadRange(*rig, "pair_separation_deg", e.separation_deg, file);
  ReadRange(*rig, "distance_mm", e.distance_mm, file);
  ReadRange(*rig, "diameter_mm", e.diameter_mm, file);
  e.rigs = rig->value("rigs", 0);
  return e;
}

void CheckStaggerModelCoversRig(const std::filesystem::path& model, const Rig& rig,
                                const Calibration& calibration) {
  const std::optional<StaggerRigEnvelope> envelope = ReadStaggerRigEnvelope(model);
  if (!envelope) {
    log::Warn(
        "{} records no training rig ({} has no \"rig\"): whether it suits this rig is "
        "not checked",
        model.string(), ProvenanceOf(model).string());
    return;
  }
  const std::string outside = envelope->Outside(MeasureStaggerRigGeometry(rig, calibration));
  if (outside.empty()) return;
  throw OptionError(
      "stagger", "learned",
      fmt::format("a model trained for a rig like this record's, and {} was not: {}. Train one "
                  "for this rig (tubescope train-stagger --like RECORD --out MODEL, "
                  "docs/stagger-learned.md) or use --stagger geometric",
                  model.string(), outside));
}

}  // namespace tubescope
