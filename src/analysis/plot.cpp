#include "analysis/plot.h"

#include <plplot/plplot.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <iterator>
#include <mutex>
#include <vector>
#include <sstream>
#include <stdexcept>

#include "base/atomic_file.h"

namespace lookat::analysis {
namespace fs = std::filesystem;
namespace {

constexpr int kWidth = 1000, kHeight = 480;
std::mutex plplot_state;  // PLplot keeps its current stream in globals

void require_cairo_driver() {
  std::vector<const char*> menus(64), names(64);  // plgFileDevs fills caller-owned arrays
  int count = static_cast<int>(names.size());
  const char** menu_data = menus.data();
  const char** name_data = names.data();
  plgFileDevs(&menu_data, &name_data, &count);
  for (int i = 0; i < count; ++i) {
    if (std::strcmp(names[i], "pngcairo") == 0) return;
  }
  throw std::runtime_error("PLplot has no pngcairo driver; install plplot-driver-cairo (scripts/install-deps.sh)");
}

// PLplot draws into a file it names itself; the file is then moved into place
// by write_file_atomically so a half-drawn plot never lands under the real name.
template <typename Draw>
void plot_to_png(const fs::path& path, bool force, Draw draw) {
  base::refuse_to_overwrite(path, force);
  const std::lock_guard lock(plplot_state);
  require_cairo_driver();
  const fs::path scratch = fs::temp_directory_path() / ("lookat-plot-" + std::to_string(::getpid()) + ".png");
  PLINT stream = 0;
  plmkstrm(&stream);
  plsdev("pngcairo");
  plsfnam(scratch.c_str());
  plspage(0, 0, kWidth, kHeight, 0, 0);
  plscolbg(255, 255, 255);
  plscol0(1, 0, 0, 0);  // colour 1 (axes, text): black
  plinit();
  pladv(0);
  draw();
  plend1();
  std::ifstream in(scratch, std::ios::binary);
  const std::string png((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  fs::remove(scratch);
  if (png.empty()) throw std::runtime_error("PLplot wrote no image for " + path.string());
  base::write_file_atomically(path, png, force);
}

// Viridis, sampled at five points (perceptually uniform, readable in grey).
void use_viridis() {
  const PLFLT position[] = {0.0, 0.25, 0.5, 0.75, 1.0};
  const PLFLT red[] = {0.267, 0.229, 0.128, 0.369, 0.993};
  const PLFLT green[] = {0.005, 0.322, 0.567, 0.789, 0.906};
  const PLFLT blue[] = {0.329, 0.546, 0.551, 0.383, 0.144};
  plscmap1n(256);
  plscmap1l(/*rgb=*/1, 5, position, red, green, blue, nullptr);
}

// Averages a wide matrix into at most `columns` columns.
Eigen::MatrixXd bin_columns(const Eigen::MatrixXd& values, Eigen::Index columns) {
  if (values.cols() <= columns) return values;
  Eigen::MatrixXd out(values.rows(), columns);
  for (Eigen::Index c = 0; c < columns; ++c) {
    const Eigen::Index begin = c * values.cols() / columns, end = (c + 1) * values.cols() / columns;
    out.col(c) = values.middleCols(begin, end - begin).rowwise().mean();
  }
  return out;
}

}  // namespace

void write_heatmap_png(const fs::path& path, const Heatmap& heatmap, bool force) {
  if (heatmap.values.rows() == 0 || heatmap.values.cols() == 0) throw std::invalid_argument("an empty heatmap");
  const Eigen::MatrixXd v = bin_columns(heatmap.values, 600);
  const double z_min = v.minCoeff(), z_max = std::max(v.maxCoeff(), v.minCoeff() + 1e-12);
  const auto rows = static_cast<int>(v.rows()), cols = static_cast<int>(v.cols());
  plot_to_png(path, force, [&] {
    use_viridis();
    plvpor(0.08, 0.86, 0.14, 0.88);
    plwind(0, 1, 0, rows);
    // plimagefr wants x-major data; row 0 of the heatmap is drawn at the top.
    std::vector<PLFLT> data(static_cast<size_t>(rows) * cols);
    std::vector<const PLFLT*> by_x(cols);
    for (int x = 0; x < cols; ++x) {
      for (int y = 0; y < rows; ++y) data[static_cast<size_t>(x) * rows + y] = v(rows - 1 - y, x);
      by_x[x] = &data[static_cast<size_t>(x) * rows];
    }
    plimagefr(const_cast<PLFLT_MATRIX>(by_x.data()), cols, rows, 0, 1, 0, rows, z_min, z_max, z_min, z_max,
              nullptr, nullptr);
    plcol0(1);
    plbox("bc", 0, 0, "bc", 0, 0);
    for (int r = 0; r < rows; ++r) {
      plmtex("lv", 0.8, 1.0 - (r + 0.5) / rows, 1.0, heatmap.row_labels.at(r).c_str());
    }
    plmtex("b", 1.2, 0.0, 0.0, "Min");
    plmtex("b", 1.2, 1.0, 1.0, "Max");
    plmtex("b", 2.6, 0.5, 0.5, heatmap.x_label.c_str());
    plmtex("t", 1.5, 0.5, 0.5, heatmap.title.c_str());
    PLFLT bar_width = 0, bar_height = 0;
    PLINT label_opts[] = {PL_COLORBAR_LABEL_RIGHT};
    const char* label_text[] = {heatmap.colorbar_label.c_str()};
    const char* axis_opts[] = {"bcvtm"};
    PLFLT ticks[] = {0};
    PLINT sub_ticks[] = {0};
    PLINT n_values[] = {2};
    PLFLT range[] = {z_min, z_max};
    const PLFLT* values[] = {range};
    plcolorbar(&bar_width, &bar_height, PL_COLORBAR_IMAGE, PL_POSITION_RIGHT | PL_POSITION_OUTSIDE | PL_POSITION_VIEWPORT,
               0.02, 0, 0.03, 1.0, 0, 1, 1, 0, 0, 0, 0, 1, label_opts, label_text, 1, axis_opts, ticks, sub_ticks,
               n_values, values);
  });
}

void write_line_plot_png(const fs::path& path, const LinePlot& plot, bool force) {
  if (plot.series.empty()) throw std::invalid_argument("a line plot without series");
  double x_min = 0, x_max = 1;
  bool first = true;
  for (const Series& s : plot.series) {
    for (double x : s.x) {
      x_min = first ? x : std::min(x_min, x);
      x_max = first ? x : std::max(x_max, x);
      first = false;
    }
  }
  if (x_max <= x_min) {  // one epoch only: centre it
    x_min -= 1;
    x_max += 1;
  }
  const double pad = 0.03 * (x_max - x_min);
  plot_to_png(path, force, [&] {
    plvpor(0.08, 0.80, 0.13, 0.9);
    plwind(x_min - pad, x_max + pad, plot.y_min, plot.y_max);
    plcol0(1);
    plbox("bcnstg", 0, 0, "bcnstgv", 0, 0);
    pllab(plot.x_label.c_str(), plot.y_label.c_str(), plot.title.c_str());
    // Dark, distinct line colours that read on white (PLplot's defaults include yellow).
    constexpr int kPalette[][3] = {{31, 119, 180}, {214, 39, 40}, {44, 160, 44}, {148, 103, 189},
                                   {255, 127, 14}, {140, 86, 75}, {23, 190, 207}, {127, 127, 127}};
    constexpr int kColours = sizeof kPalette / sizeof kPalette[0];
    for (int i = 0; i < kColours; ++i) plscol0(2 + i, kPalette[i][0], kPalette[i][1], kPalette[i][2]);
    const int n = static_cast<int>(plot.series.size());
    std::vector<PLINT> options(n, PL_LEGEND_LINE | PL_LEGEND_SYMBOL), colours(n), styles(n, 1);
    std::vector<PLFLT> widths(n, 2.0), scales(n, 1.0);
    std::vector<PLINT> symbol_numbers(n, 3);
    std::vector<const char*> labels(n), symbols(n, "#(728)");
    for (int i = 0; i < n; ++i) {
      const Series& s = plot.series[i];
      colours[i] = 2 + i % kColours;  // cmap0 colours 2.. (0 is the background, 1 black)
      plcol0(colours[i]);
      plwidth(2.0);
      plline(static_cast<PLINT>(s.x.size()), s.x.data(), s.y.data());
      plstring(static_cast<PLINT>(s.x.size()), s.x.data(), s.y.data(), symbols[i]);
      labels[i] = s.label.c_str();
    }
    plwidth(1.0);
    PLFLT legend_width = 0, legend_height = 0;
    pllegend(&legend_width, &legend_height, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX,
             PL_POSITION_RIGHT | PL_POSITION_OUTSIDE, 0.02, 0, 0.08, 0, 1, 1, 0, 0, n, options.data(), 1.0, 1.0,
             2.0, 0.0, colours.data(), labels.data(), nullptr, nullptr, nullptr, nullptr, colours.data(),
             styles.data(), widths.data(), colours.data(), scales.data(), symbol_numbers.data(), symbols.data());
  });
}

}  // namespace lookat::analysis
