// The report's first screen: the test in a few lines (frames and their time span, each
// section's diameter change with its sigma, the largest bulge and its onset, the cycles, the
// rig alarms, the calibration's verdict, the failed frames), then a table of contents of the
// sections below it (docs/reports.md).
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace tubescope {

struct ReportSummary {
  int done = 0, failed = 0, pending = 0;
  std::optional<double> first_s, last_s;  // the done frames' time span
  struct Section {
    double height_mm = 0.;
    int first_frame = 0, last_frame = 0;
    double change_mm = 0.;           // corrected diameter, last done frame less the first
    std::optional<double> sigma_mm;  // of the change (the two frames' sigmas, independent)
  };
  std::vector<Section> sections;
  struct Bulge {
    int frame = 0;
    double amplitude_mm = 0., height_mm = 0., angle_deg = 0.;
  };
  std::optional<Bulge> largest_bulge;
  std::optional<int> onset_frame;
  bool loading_history = false;
  int cycles = 0;
  int alarms = 0;
  std::string calibration;  // its verdict, empty: none in the database
  std::vector<int> failed_frames;
};

// The summary box (HTML, id "summary").
std::string SummaryHtml(const ReportSummary& s);

// Gives every <h2> of `body` an id (its own where it has one, else one made from its text) and
// returns the table of contents linking them (HTML, id "contents").
std::string TableOfContents(std::string& body);

}  // namespace tubescope
