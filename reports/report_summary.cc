#include "reports/report_summary.h"

#include <fmt/core.h>

#include <cctype>
#include <cmath>
#include <set>

namespace tubescope {
namespace {

std::string FrameList(const std::vector<int>& frames) {
  std::string out;
  const std::size_t shown = std::min<std::size_t>(frames.size(), 12);
  for (std::size_t i = 0; i < shown; ++i) out += (i ? ", " : "") + std::to_string(frames[i]);
  if (frames.size() > shown) out += fmt::format(" and {} more", frames.size() - shown);
  return out;
}

std::string Row(const std::string& what, const std::string& value) {
  return "<tr><th class=l>" + what + "</th><td class=l>" + value + "</td></tr>\n";
}

std::string SectionsCell(const ReportSummary& s) {
  if (s.sections.empty()) return "no corrected diameter";
  std::string out;
  for (const ReportSummary::Section& x : s.sections) {
    out +=
        fmt::format("{}{:g} mm: {:+.3f} mm", out.empty() ? "" : "<br>", x.height_mm, x.change_mm);
    out += x.sigma_mm ? fmt::format(" ± {:.3f}", *x.sigma_mm) : std::string(" (no σ)");
    out += fmt::format(" (frame {} → {})", x.first_frame, x.last_frame);
  }
  return out;
}

std::string BulgeCell(const ReportSummary& s) {
  if (!s.largest_bulge) return "none measured";
  const auto& b = *s.largest_bulge;
  std::string out = fmt::format("{:.2f} mm at frame {}, {:.0f} mm high, {:.0f}°", b.amplitude_mm,
                                b.frame, b.height_mm, b.angle_deg);
  out += s.onset_frame ? fmt::format("; onset at frame {}", *s.onset_frame)
                       : std::string("; no onset (within the noise band)");
  return out;
}

}  // namespace

std::string SummaryHtml(const ReportSummary& s) {
  std::string h = "<div id=summary class=summary><h2 id=summary-title>Summary</h2><table>\n";
  std::string frames = fmt::format("{} done, {} failed, {} pending", s.done, s.failed, s.pending);
  if (s.first_s && s.last_s) {
    frames += fmt::format(" over {:.0f} s ({:.1f} min)", *s.last_s - *s.first_s,
                          (*s.last_s - *s.first_s) / 60.);
  }
  h += Row("frames", frames);
  h += Row("diameter change (corrected, ± 1 σ)", SectionsCell(s));
  h += Row("largest bulge", BulgeCell(s));
  h += Row("cycles", s.loading_history ? std::to_string(s.cycles)
                                       : std::string("no loading history imported"));
  h += Row("rig alarms", s.alarms == 0 ? std::string("none")
                                       : fmt::format("<b>{}</b> (the event log below)", s.alarms));
  h += Row("calibration", s.calibration.empty() ? std::string("none in the database")
                                                : "<b>" + s.calibration + "</b>");
  h += Row("failed frames",
           s.failed_frames.empty() ? std::string("none") : FrameList(s.failed_frames));
  return h + "</table></div>\n";
}

std::string TableOfContents(std::string& body) {
  std::string toc = "<div id=contents><b>Contents</b>: ";
  std::set<std::string> used;
  std::size_t at = 0;
  bool first = true;
  while ((at = body.find("<h2", at)) != std::string::npos) {
    const std::size_t open_end = body.find('>', at);
    const std::size_t close = body.find("</h2>", open_end);
    if (open_end == std::string::npos || close == std::string::npos) break;
    const std::string tag = body.substr(at, open_end - at);
    const std::string title = body.substr(open_end + 1, close - open_end - 1);
    std::string id;
    if (const auto p = tag.find("id="); p != std::string::npos) {
      id = tag.substr(p + 3);
      id = id.substr(0, id.find_first_of(" >"));
    } else {
      for (char ch : title) {
        if (ch == '<') break;
        if (std::isalnum(static_cast<unsigned char>(ch))) {
          id += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
        } else if (!id.empty() && id.back() != '-') {
          id += '-';
        }
      }
      while (!id.empty() && id.back() == '-') id.pop_back();
      const std::string base = id.empty() ? "section" : id;
      id = base;
      for (int k = 2; used.count(id); ++k) id = base + "-" + std::to_string(k);
      body.insert(at + 3, " id=" + id);
    }
    used.insert(id);
    if (id != "summary-title") {
      toc += (first ? "" : " · ") + ("<a href=\"#" + id + "\">" + title + "</a>");
      first = false;
    }
    at = body.find("</h2>", at) + 5;
  }
  return toc + "</div>\n";
}

}  // namespace tubescope
