// PNG plots for the report, drawn with PLplot's cairo driver.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

namespace lookat::analysis {

struct Heatmap {
  std::string title;
  std::vector<std::string> row_labels;  ///< one per row of values, drawn top to bottom
  Eigen::MatrixXd values;               ///< rows x columns; wide rows are averaged into pixel columns
  std::string x_label;                  ///< the columns run from "Min" (left) to "Max" (right)
  std::string colorbar_label;
};

struct Series {
  std::string label;
  std::vector<double> x, y;
};

struct LinePlot {
  std::string title, x_label, y_label;
  std::vector<Series> series;
  double y_min = 0, y_max = 1;
};

/// \brief Writes the heatmap, with a colour bar, as a PNG (atomically; refuses
/// to replace a file without force).
void write_heatmap_png(const std::filesystem::path& path, const Heatmap& heatmap, bool force);

/// \brief Writes the lines (with markers and a legend) as a PNG.
void write_line_plot_png(const std::filesystem::path& path, const LinePlot& plot, bool force);

}  // namespace lookat::analysis
