// The study as a web page: report/index.html beside REPORT.md, with its plots
// as SVG written here, its tables, and each cell's rollout videos re-encoded
// for the page. The folder opens from file:// with no network and no browser
// flags: nothing is fetched at view time, and there is no script to load data
// (browsers refuse fetch from file://); the page is plain HTML and SVG.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "analysis/plot.h"
#include "analysis/report.h"

namespace lookat::analysis {

/// A row of an interval chart: a rate, its interval, and a reference mark
/// (NaN: none), e.g. the paper's success.
struct IntervalRow {
  std::string label;
  double value = 0, low = 0, high = 0;
  double reference = NAN;
};

/// \brief An SVG chart of rates in [0, 1] with their intervals, one row each.
std::string svg_interval_chart(const std::vector<IntervalRow>& rows, const std::string& reference_name = "");
/// \brief An SVG line chart (lines: true) or labelled scatter of the series
/// (the PNG plots' Series), y in [0, 1], x over the points' range.
std::string svg_xy_chart(const std::vector<Series>& series, const std::string& x_label, const std::string& y_label,
                         bool lines);

/// \brief Text safe inside HTML (& < > " ').
std::string html_escape(const std::string& text);

/// \brief Writes study_dir/report/: index.html and the videos it shows
/// (report/videos/, re-encoded from the cells' test evaluations by
/// sim::transcode_for_web; one already there and newer than its source is
/// kept). Returns the page's path.
std::filesystem::path write_report_page(const std::filesystem::path& study_dir, const StudyReport& report);

}  // namespace lookat::analysis
