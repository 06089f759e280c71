#include "reports/stagger_methods_section.h"

#include <algorithm>
#include <cmath>

#include <fmt/core.h>

namespace tubescope {
namespace {

struct PairEstimates {
  std::map<std::string, std::map<int, StaggerEstimateRow>> by_method;  // method -> frame -> row
};

ChartSeries Curve(const std::string& name, const std::map<int, StaggerEstimateRow>& rows,
                  const std::map<int, double>& time_of, bool x_component, ChartStyle style,
                  const unsigned char (&rgb)[3]) {
  ChartSeries s;
  s.name = name;
  s.style = style;
  std::copy(rgb, rgb + 3, s.rgb);
  for (const auto& [frame, e] : rows) {
    const auto t = time_of.find(frame);
    s.x.push_back(t == time_of.end() ? frame : t->second);
    s.y.push_back(x_component ? e.px_mm : e.pz_mm);
  }
  return s;
}

}  // namespace

std::string StaggerMethodsSection(const std::vector<std::pair<int, StaggerEstimateRow>>& estimates,
                                  const std::map<int, double>& time_of, const ChartWriter& chart) {
  std::map<std::string, PairEstimates> pairs;
  bool any_learned = false;
  for (const auto& [frame, e] : estimates) {
    pairs[e.pair].by_method[e.method][frame] = e;
    any_learned |= e.method == "learned";
  }
  if (!any_learned) return "";
  std::string h =
      "<h2>Stagger: geometric and learned estimates</h2>\n<p>Both estimates of each moved "
      "pair's shift P_M (processed with <code>--stagger both</code>; the geometric one corrects "
      "the cloud). docs/stagger-learned.md</p>\n";
  const unsigned char red[3] = {200, 40, 40}, blue[3] = {40, 40, 200};
  const unsigned char light_red[3] = {240, 140, 140}, light_blue[3] = {140, 140, 240};
  h += "<table><tr><th>pair</th><th>frames</th><th>median |difference| (mm)</th>"
       "<th>largest |difference| (mm)</th><th>geometric s/frame</th><th>learned s/frame</th></tr>\n";
  for (const auto& [pair, p] : pairs) {
    const auto g = p.by_method.find("geometric"), l = p.by_method.find("learned");
    if (g == p.by_method.end() || l == p.by_method.end()) continue;
    std::vector<double> diff;
    double gs = 0., ls = 0.;
    for (const auto& [frame, e] : g->second) {
      const auto other = l->second.find(frame);
      if (other == l->second.end()) continue;
      diff.push_back(std::hypot(e.px_mm - other->second.px_mm, e.pz_mm - other->second.pz_mm));
      gs += e.seconds;
      ls += other->second.seconds;
    }
    if (diff.empty()) continue;
    std::vector<double> sorted = diff;
    std::sort(sorted.begin(), sorted.end());
    const double n = static_cast<double>(diff.size());
    h += fmt::format(
        "<tr><td>{}</td><td>{}</td><td>{:.3f}</td><td>{:.3f}</td><td>{:.3f}</td><td>{:.3f}</td>"
        "</tr>\n",
        pair, diff.size(), sorted[sorted.size() / 2], sorted.back(), gs / n, ls / n);
    h += chart("stagger_methods_" + pair,
               {Curve("px geometric", g->second, time_of, true, ChartStyle::kLine, red),
                Curve("px learned", l->second, time_of, true, ChartStyle::kMarkers, light_red),
                Curve("pz geometric", g->second, time_of, false, ChartStyle::kLine, blue),
                Curve("pz learned", l->second, time_of, false, ChartStyle::kMarkers, light_blue)},
               {"pair " + pair + ": geometric and learned P_M", "time (s)", "shift (mm)", 900, 400});
  }
  return h + "</table>\n";
}

}  // namespace tubescope
