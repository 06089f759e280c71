#include "registration/pcf.h"

#include <Eigen/Geometry>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <fmt/core.h>

#include "core/util/error.h"

namespace tubescope {
namespace {

const std::map<std::string, PcfKind>& Known() {
  static const std::map<std::string, PcfKind> known = {
      {"PIPE", PcfKind::kPipe},
      {"ELBOW", PcfKind::kElbow},
      {"BEND", PcfKind::kElbow},
      {"TEE", PcfKind::kTee},
      {"FLANGE", PcfKind::kFlange},
      {"FLANGE-BLIND", PcfKind::kFlange},
      {"REDUCER-CONCENTRIC", PcfKind::kReducerConcentric},
      {"REDUCER-ECCENTRIC", PcfKind::kReducerEccentric},
      {"VALVE", PcfKind::kValve},
      {"SUPPORT", PcfKind::kSupport},
      // Parsed, not sampled.
      {"VALVE-ANGLE", PcfKind::kOtherKnown},
      {"OLET", PcfKind::kOtherKnown},
      {"CAP", PcfKind::kOtherKnown},
      {"FILTER", PcfKind::kOtherKnown},
      {"INSTRUMENT", PcfKind::kOtherKnown},
      {"INSTRUMENT-DIAL", PcfKind::kOtherKnown},
      {"Y-PIECE-FITTING", PcfKind::kOtherKnown},
      {"BEND-TEED", PcfKind::kOtherKnown},
      {"ELBOW-TEED", PcfKind::kOtherKnown},
      {"CROSS", PcfKind::kOtherKnown},
      {"COUPLING", PcfKind::kOtherKnown},
      {"GASKET", PcfKind::kOtherKnown},
      {"WELD", PcfKind::kOtherKnown},
  };
  return known;
}

// Header records (column 1) that are not components.
const std::set<std::string>& Headers() {
  static const std::set<std::string> h = {"ISOGEN-FILES",
                                          "UNITS-BORE",
                                          "UNITS-CO-ORDS",
                                          "UNITS-WEIGHT",
                                          "UNITS-BOLT-DIA",
                                          "UNITS-BOLT-LENGTH",
                                          "UNITS-WEIGHT-LENGTH",
                                          "PIPELINE-REFERENCE",
                                          "PROJECT-IDENTIFIER",
                                          "AREA",
                                          "DATE-DMY",
                                          "REVISION",
                                          "PIPING-SPEC",
                                          "START-CO-ORDS",
                                          "END-CONNECTION-PIPELINE",
                                          "MESSAGE-SQUARE",
                                          "MESSAGE-CIRCLE",
                                          "ISO-PROJECTION",
                                          "NORTH-DIRECTION"};
  return h;
}

double Scale(const std::string& unit, const std::filesystem::path& file, int line,
             const char* key) {
  if (unit == "MM") return 1.;
  if (unit == "INCH" || unit == "INCHES") return 25.4;
  if (unit == "METRE" || unit == "M") return 1000.;
  throw InputError(file, line, std::string(key) + ": expected MM or INCH, got '" + unit + "'");
}

std::vector<double> Numbers(std::istringstream& in, int n, const std::filesystem::path& file,
                            int line, const std::string& key) {
  std::vector<double> v;
  std::string tok;
  while (static_cast<int>(v.size()) < n && in >> tok) {
    try {
      std::size_t used = 0;
      v.push_back(std::stod(tok, &used));
      if (used != tok.size()) throw std::invalid_argument(tok);
    } catch (const std::exception&) {
      throw InputError(file, line, key + ": expected a number, got '" + tok + "'");
    }
    // Plant coordinates within 1000 km, in any of the units (an inch of 1e9 is damage).
    if (!std::isfinite(v.back()) || std::abs(v.back()) > 1e9) {
      throw InputError(file, line,
                       key + ": expected a finite number within 1e9, got '" + tok + "'");
    }
  }
  if (static_cast<int>(v.size()) < n) {
    throw InputError(
        file, line,
        key + ": expected " + std::to_string(n) + " numbers, got " + std::to_string(v.size()));
  }
  return v;
}

}  // namespace

std::map<std::string, int> PcfFile::Counts() const {
  std::map<std::string, int> c;
  for (const PcfComponent& x : components) ++c[x.type];
  return c;
}

double PcfFile::PipeLengthMm() const {
  double len = 0.;
  for (const PcfComponent& x : components) {
    if (x.kind == PcfKind::kPipe && x.end_points.size() >= 2) {
      len += (x.end_points[1].p - x.end_points[0].p).norm();
    }
  }
  return len;
}

namespace {

// The PCF text line by line: top-level lines start a header value, a component or MATERIALS
// (the rest of the file, ignored); indented lines are the current component's attributes.
class PcfParser {
 public:
  explicit PcfParser(const std::filesystem::path& file) : file_(file) {}

  void Line(const std::string& raw, int line) {
    const bool indented = raw[0] == ' ' || raw[0] == '\t';
    std::istringstream ss(raw);
    std::string key;
    ss >> key;
    if (in_materials_) return;
    if (!indented) {
      TopLevel(key, ss, line);
    } else if (!skipping_ && current_) {  // else: attributes of a header or skipped component
      Attribute(key, ss, line);
    }
  }
  PcfFile& pcf() { return pcf_; }

 private:
  void TopLevel(const std::string& key, std::istringstream& ss, int line) {
    current_ = nullptr;
    skipping_ = false;
    if (key == "MATERIALS") {
      in_materials_ = true;
      return;
    }
    if (Headers().count(key)) {
      std::string value;
      std::getline(ss >> std::ws, value);
      if (key == "UNITS-CO-ORDS") {
        pcf_.units_coords = value;
        coord_scale_ = Scale(value, file_, line, "UNITS-CO-ORDS");
      } else if (key == "UNITS-BORE") {
        pcf_.units_bore = value;
        bore_scale_ = Scale(value, file_, line, "UNITS-BORE");
      } else if (key == "PIPELINE-REFERENCE") {
        pcf_.pipeline_reference = value;
      }
      return;
    }
    const auto it = Known().find(key);
    if (it == Known().end()) {
      pcf_.skipped.push_back({key, line});
      skipping_ = true;
      return;
    }
    pcf_.components.push_back({});
    current_ = &pcf_.components.back();
    current_->type = key;
    current_->kind = it->second;
    current_->line = line;
  }

  PcfPoint Point(std::istringstream& ss, bool with_bore, int line, const std::string& key) const {
    const auto v = Numbers(ss, with_bore ? 4 : 3, file_, line, key);
    PcfPoint p;
    p.p = Eigen::Vector3d(v[0], v[1], v[2]) * coord_scale_;
    if (with_bore) {
      p.bore_mm = v[3] * bore_scale_;
      if (p.bore_mm < 0. || p.bore_mm > kMaxBoreMm) {
        throw InputError(file_, line,
                         key + ": expected a bore from 0 to " + std::to_string(kMaxBoreMm) +
                             " mm, got " + std::to_string(p.bore_mm));
      }
    }
    return p;
  }

  void Attribute(const std::string& key, std::istringstream& ss, int line) {
    if (key == "END-POINT") {
      current_->end_points.push_back(Point(ss, true, line, key));
    } else if (key == "CENTRE-POINT") {
      current_->centre = Point(ss, false, line, key).p;
    } else if (key == "BRANCH1-POINT") {
      current_->branch1 = Point(ss, true, line, key);
    } else if (key == "CO-ORDS") {
      // SUPPORT and some instruments: a position with a bore (the bore is optional).
      const auto v = Numbers(ss, 3, file_, line, key);
      PcfPoint p;
      p.p = Eigen::Vector3d(v[0], v[1], v[2]) * coord_scale_;
      double bore = 0.;
      if (ss >> bore) p.bore_mm = bore * bore_scale_;
      current_->co_ords = p;
    } else {
      std::string value;
      std::getline(ss >> std::ws, value);
      current_->attributes[key] = value;
    }
  }

  const std::filesystem::path& file_;
  PcfFile pcf_;
  double coord_scale_ = 1., bore_scale_ = 1.;
  PcfComponent* current_ = nullptr;
  bool in_materials_ = false, skipping_ = false;
};

// InputError: a file of `lines` lines with no component PCF defines, its unknown keywords
// listed.
[[noreturn]] void NoComponents(const PcfFile& pcf, const std::filesystem::path& file, int lines) {
  std::map<std::string, int> unknown;
  for (const PcfSkipped& s : pcf.skipped) ++unknown[s.type];
  std::string list;
  for (const auto& [type, n] : unknown) {
    if (list.size() > 200) {
      list += ", ...";
      break;
    }
    list += (list.empty() ? "" : ", ") + type + (n > 1 ? " x" + std::to_string(n) : "");
  }
  throw InputError(file, "",
                   "no piping component PCF defines (PIPE, ELBOW, BEND, TEE, FLANGE, VALVE, "
                   "REDUCER-..., SUPPORT, ...) in " +
                       std::to_string(lines) + " lines" +
                       (list.empty() ? "" : "; unknown keywords: " + list));
}

// Each component has the points its kind needs (InputError naming its line otherwise).
void CheckComponents(const PcfFile& pcf, const std::filesystem::path& file) {
  for (const PcfComponent& c : pcf.components) {
    const bool two_ends = c.kind == PcfKind::kPipe || c.kind == PcfKind::kElbow ||
                          c.kind == PcfKind::kTee || c.kind == PcfKind::kFlange ||
                          c.kind == PcfKind::kReducerConcentric ||
                          c.kind == PcfKind::kReducerEccentric || c.kind == PcfKind::kValve;
    if (two_ends && c.end_points.size() < 2) {
      throw InputError(
          file, c.line,
          c.type + ": expected two END-POINT lines, got " + std::to_string(c.end_points.size()));
    }
    if ((c.kind == PcfKind::kElbow || c.kind == PcfKind::kTee) && !c.centre) {
      throw InputError(file, c.line, c.type + ": expected a CENTRE-POINT");
    }
    if (c.kind == PcfKind::kElbow) {
      // The tangent-intersection point lies off both ends, and the ends do not double back.
      const Eigen::Vector3d t1 = *c.centre - c.end_points[0].p, t2 = c.end_points[1].p - *c.centre;
      if (t1.norm() < 1e-6 || t2.norm() < 1e-6 || t1.normalized().dot(t2.normalized()) < -0.999) {
        throw InputError(file, c.line,
                         c.type +
                             ": CENTRE-POINT must lie off both END-POINTs, at a bend below "
                             "180 degrees");
      }
    }
    if (c.kind == PcfKind::kTee && !c.branch1) {
      throw InputError(file, c.line, "TEE: expected a BRANCH1-POINT");
    }
  }
}

}  // namespace

PcfFile ReadPcf(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file, "", "a readable PCF file");
  PcfParser parser(file);
  std::string raw;
  int line = 0;
  while (std::getline(in, raw)) {
    ++line;
    if (!raw.empty() && raw.back() == '\r') raw.pop_back();
    if (raw.find_first_not_of(" \t") == std::string::npos) continue;
    parser.Line(raw, line);
  }
  PcfFile& pcf = parser.pcf();
  if (pcf.components.empty()) NoComponents(pcf, file, line);
  CheckComponents(pcf, file);
  return std::move(pcf);
}

namespace {

// Unit vectors u, v perpendicular to `axis`.
void Basis(const Eigen::Vector3d& axis, Eigen::Vector3d* u, Eigen::Vector3d* v) {
  const Eigen::Vector3d a = axis.normalized();
  const Eigen::Vector3d t =
      std::abs(a.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  *u = a.cross(t).normalized();
  *v = a.cross(*u);
}

struct Sampler {
  DesignCloud* out;
  double step;
  int component = 0;

  // Refuses to grow the cloud past kMaxDesignPoints (a huge file or a tiny spacing).
  int Count(double length) const {
    const double n = std::ceil(length / step);
    if (!(n <= static_cast<double>(kMaxDesignPoints)) ||
        out->points.size() + static_cast<std::size_t>(n) > kMaxDesignPoints) {
      throw Error(
          fmt::format("design cloud: more than {} points at a spacing of {:g} mm "
                      "(component {}); sample with a larger spacing",
                      kMaxDesignPoints, step, component + 1));
    }
    return static_cast<int>(n);
  }

  void Ring(const Eigen::Vector3d& c, const Eigen::Vector3d& axis, double r) {
    if (r <= 0.) return;
    Eigen::Vector3d u, v;
    Basis(axis, &u, &v);
    const int n = std::max(8, Count(2. * M_PI * r));
    for (int i = 0; i < n; ++i) {
      const double t = 2. * M_PI * i / n;
      out->points.push_back((c + r * (std::cos(t) * u + std::sin(t) * v)).cast<float>());
      out->component.push_back(component);
    }
  }
  // Cylinder or cone from a (radius ra) to b (radius rb).
  void Frustum(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double ra, double rb) {
    const double len = (b - a).norm();
    if (len < 1e-9) return;
    const int n = std::max(1, Count(len));
    for (int k = 0; k <= n; ++k) {
      const double s = static_cast<double>(k) / n;
      Ring(a + s * (b - a), b - a, ra + s * (rb - ra));
    }
  }
  // Annulus in the plane through c perpendicular to axis, radii r0..r1.
  void Annulus(const Eigen::Vector3d& c, const Eigen::Vector3d& axis, double r0, double r1) {
    for (double r = r0; r <= r1 + 1e-9; r += step) Ring(c, axis, r);
  }
  void Flange(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) {
    const double R = 1.6 * r;
    Frustum(a, b, R, R);
    Annulus(a, b - a, r, R);
    Annulus(b, b - a, r, R);
  }
  // Torus segment: the spine is the arc from e1 to e2 around the bend's centre O, the arc's
  // points interpolated by slerp between the unit quaternions rotating (e1 - O) into place.
  void Bend(const Eigen::Vector3d& e1, const Eigen::Vector3d& e2, const Eigen::Vector3d& c,
            double r) {
    const Eigen::Vector3d t1 = (c - e1).normalized(), t2 = (e2 - c).normalized();
    const double deflection = std::acos(std::clamp(t1.dot(t2), -1., 1.));
    if (deflection < 1e-6) {
      Frustum(e1, e2, r, r);
      return;
    }
    const double bend_radius = (c - e1).norm() / std::tan(deflection / 2.);
    const Eigen::Vector3d k = t1.cross(t2).normalized();
    const Eigen::Vector3d n1 = k.cross(t1);  // towards the inside of the bend
    const Eigen::Vector3d o = e1 + bend_radius * n1;
    const Eigen::Quaterniond q0 = Eigen::Quaterniond::Identity();
    const Eigen::Quaterniond q1(Eigen::AngleAxisd(deflection, k));
    const double arc = bend_radius * deflection;
    const int n = std::max(2, Count(arc));
    for (int i = 0; i <= n; ++i) {
      const Eigen::Quaterniond q = q0.slerp(static_cast<double>(i) / n, q1);
      const Eigen::Vector3d spine = o + q * (e1 - o);
      const Eigen::Vector3d tangent = q * t1;
      Ring(spine, tangent, r);
    }
  }
};

}  // namespace

void DesignCloudOptions::Check() const {
  options::Expect(spacing_mm >= 0.01 && std::isfinite(spacing_mm), "spacing_mm", spacing_mm,
                  "a spacing >= 0.01 mm");
}

DesignCloud SampleDesign(const PcfFile& pcf, const DesignCloudOptions& o) {
  o.Check();
  DesignCloud out;
  Sampler s{&out, o.spacing_mm};
  for (std::size_t i = 0; i < pcf.components.size(); ++i) {
    const PcfComponent& c = pcf.components[i];
    s.component = static_cast<int>(i);
    const std::size_t before = out.points.size();
    const Eigen::Vector3d a = c.end_points.size() > 0 ? c.end_points[0].p : Eigen::Vector3d::Zero();
    const Eigen::Vector3d b = c.end_points.size() > 1 ? c.end_points[1].p : a;
    const double ra = c.end_points.size() > 0 ? c.end_points[0].bore_mm / 2. : 0.;
    const double rb = c.end_points.size() > 1 ? c.end_points[1].bore_mm / 2. : ra;
    switch (c.kind) {
      case PcfKind::kPipe:
        s.Frustum(a, b, ra, ra);
        break;
      case PcfKind::kElbow:
        s.Bend(a, b, *c.centre, ra);
        break;
      case PcfKind::kReducerConcentric:
      case PcfKind::kReducerEccentric:
        s.Frustum(a, b, ra, rb);
        break;
      case PcfKind::kFlange:
        s.Flange(a, b, ra);
        break;
      case PcfKind::kTee: {
        // The run: the two of {E1, E2, B1} most nearly opposite about the centre.
        const Eigen::Vector3d m = *c.centre;
        std::vector<PcfPoint> p = {c.end_points[0], c.end_points[1], *c.branch1};
        int best_i = 0, best_j = 1;
        double best = 2.;
        for (int x = 0; x < 3; ++x) {
          for (int y = x + 1; y < 3; ++y) {
            const double cosang = (p[x].p - m).normalized().dot((p[y].p - m).normalized());
            if (cosang < best) {
              best = cosang;
              best_i = x;
              best_j = y;
            }
          }
        }
        const int branch = 3 - best_i - best_j;
        s.Frustum(p[best_i].p, p[best_j].p, p[best_i].bore_mm / 2., p[best_j].bore_mm / 2.);
        s.Frustum(m, p[branch].p, p[branch].bore_mm / 2., p[branch].bore_mm / 2.);
        break;
      }
      case PcfKind::kValve: {
        const Eigen::Vector3d d = b - a;
        s.Flange(a, a + 0.15 * d, ra);
        s.Frustum(a + 0.15 * d, a + 0.5 * d, ra, 0.6 * ra);
        s.Frustum(a + 0.5 * d, a + 0.85 * d, 0.6 * ra, rb);
        s.Flange(a + 0.85 * d, b, rb);
        break;
      }
      case PcfKind::kSupport:
      case PcfKind::kOtherKnown:
        break;
    }
    if (out.points.size() > before) {
      ++out.sampled[c.type];
    } else {
      ++out.not_sampled[c.type];
    }
  }
  return out;
}

DesignCloud SampleCylinder(double diameter_mm, double height_mm, const DesignCloudOptions& o) {
  DesignCloud out;
  Sampler s{&out, o.spacing_mm};
  s.Frustum(Eigen::Vector3d::Zero(), Eigen::Vector3d(0., height_mm, 0.), diameter_mm / 2.,
            diameter_mm / 2.);
  out.sampled["cylinder"] = 1;
  return out;
}

}  // namespace tubescope
