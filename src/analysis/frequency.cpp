#include "analysis/frequency.h"

#include <fftw3.h>

#include <cmath>
#include <complex>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "analysis/plot.h"
#include "base/atomic_file.h"
#include "data/dataset.h"
#include "data/normalizer.h"
#include "spaces/spaces.h"

namespace lookat::analysis {
namespace fs = std::filesystem;
namespace {
std::mutex fftw_planner;  // FFTW's planner is not thread-safe; executing a plan is
}

Eigen::VectorXd log_spectrum(const Eigen::MatrixXd& signals) {
  const int n = static_cast<int>(signals.rows());
  if (n < 2 || signals.cols() == 0) throw std::invalid_argument("a spectrum needs at least 2 samples of 1 signal");
  const int bins = n / 2 + 1;
  double* in = fftw_alloc_real(n);
  fftw_complex* out = fftw_alloc_complex(bins);
  fftw_plan plan;
  {
    const std::lock_guard lock(fftw_planner);
    plan = fftw_plan_dft_r2c_1d(n, in, out, FFTW_ESTIMATE);
  }
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(bins);
  for (Eigen::Index m = 0; m < signals.cols(); ++m) {
    Eigen::Map<Eigen::VectorXd>(in, n) = signals.col(m);
    fftw_execute(plan);
    for (int k = 0; k < bins; ++k) sum[k] += std::log1p(std::hypot(out[k][0], out[k][1]));
  }
  {
    const std::lock_guard lock(fftw_planner);
    fftw_destroy_plan(plan);
  }
  fftw_free(in);
  fftw_free(out);
  return sum / static_cast<double>(signals.cols());
}

double high_frequency_content(const Eigen::VectorXd& spectrum) {
  if (spectrum.size() < 2) throw std::invalid_argument("a spectrum of fewer than 2 bins has no upper half");
  const Eigen::Index lower_half = spectrum.size() / 2;
  return spectrum.tail(spectrum.size() - lower_half).mean();
}

FrequencyAnalysis analyse_dataset(const fs::path& dataset, const std::vector<std::string>& space_names,
                                  const robot::RobotModel& model, spaces::RotationFrame frame) {
  const data::DatasetReader reader(dataset);
  reader.check_finite();
  FrequencyAnalysis analysis;
  analysis.task = reader.info().task;
  analysis.num_demos = reader.info().num_demos;
  if (analysis.num_demos == 0) throw std::invalid_argument(dataset.string() + " has no demonstrations");
  std::vector<data::Episode> episodes;
  for (int i = 0; i < analysis.num_demos; ++i) {
    episodes.push_back(reader.episode(i, /*images=*/false));
    analysis.samples += episodes.back().length();
  }
  for (const std::string& name : space_names) {
    const spaces::Space& space = spaces::by_name(name);
    Eigen::MatrixXd states(analysis.samples, space.dim), actions(analysis.samples, space.dim);
    long row = 0;
    for (const data::Episode& e : episodes) {
      for (int t = 0; t < e.length(); ++t, ++row) {
        states.row(row) = spaces::encode(space, model, e.qpos[t], frame).transpose();
        actions.row(row) = spaces::encode(space, model, e.actions[t], frame).transpose();
      }
    }
    // The policy normalises states and actions separately (policy::train).
    const data::Normalizer state_norm = data::Normalizer::fit(states), action_norm = data::Normalizer::fit(actions);
    Eigen::MatrixXd signals(analysis.samples, 2 * space.dim);
    for (long r = 0; r < analysis.samples; ++r) {
      signals.row(r).head(space.dim) = state_norm.normalize(states.row(r).transpose()).transpose();
      signals.row(r).tail(space.dim) = action_norm.normalize(actions.row(r).transpose()).transpose();
    }
    SpaceSpectrum s{std::string(space.name), space.dim, log_spectrum(signals), 0};
    s.hfc = high_frequency_content(s.spectrum);
    analysis.spaces.push_back(std::move(s));
  }
  return analysis;
}

FrequencyFiles frequency_files(const fs::path& out_dir) {
  return {out_dir / "spectrum.csv", out_dir / "hfc.json", out_dir / "heatmap.png"};
}

FrequencyFiles write_frequency_outputs(const FrequencyAnalysis& analysis, const fs::path& out_dir, bool force) {
  const FrequencyFiles files = frequency_files(out_dir);
  for (const fs::path& p : {files.csv, files.json, files.heatmap}) {
    base::refuse_to_overwrite(p, force);
  }
  fs::create_directories(out_dir);
  std::ostringstream csv;
  csv.precision(9);
  csv << "space";
  const Eigen::Index bins = analysis.spaces.empty() ? 0 : analysis.spaces.front().spectrum.size();
  for (Eigen::Index k = 0; k < bins; ++k) csv << ",bin_" << k;
  csv << "\n";
  nlohmann::json json = {{"task", analysis.task}, {"num_demos", analysis.num_demos},
                         {"samples", analysis.samples}, {"bins", bins}, {"spaces", nlohmann::json::array()}};
  Eigen::MatrixXd heat(analysis.spaces.size(), bins);
  std::vector<std::string> labels;
  for (size_t i = 0; i < analysis.spaces.size(); ++i) {
    const SpaceSpectrum& s = analysis.spaces[i];
    csv << s.space;
    for (Eigen::Index k = 0; k < s.spectrum.size(); ++k) csv << "," << s.spectrum[k];
    csv << "\n";
    json["spaces"].push_back({{"space", s.space}, {"dim", s.dim}, {"hfc", s.hfc}});
    heat.row(i) = s.spectrum.transpose();
    labels.push_back(s.space);
  }
  base::write_file_atomically(files.csv, csv.str(), force);
  Heatmap h;
  h.title = "Frequency spectra, " + analysis.task + " (" + std::to_string(analysis.num_demos) + " demos)";
  h.row_labels = labels;
  h.values = heat;
  h.x_label = "frequency (Min to Max)";
  h.colorbar_label = "mean log(1 + |X|)";
  write_heatmap_png(files.heatmap, h, force);
  base::write_file_atomically(files.json, json.dump(2) + "\n", force);  // last: marks the analysis complete
  return files;
}

}  // namespace lookat::analysis
