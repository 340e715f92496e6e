// The paper's frequency analysis (§V-D, Fig. 4): how much high-frequency
// content the demonstrations have once encoded into a state-action space.
#pragma once

#include <Eigen/Core>

#include <filesystem>
#include <string>
#include <vector>

#include "robot/robot_model.h"
#include "spaces/spaces.h"

namespace lookat::analysis {

/// \brief X_k = (1/M) Σ_m log(1 + |FFT(x_m)_k|) for the M columns of `signals`
/// (N samples each), k = 0 .. N/2 (the real FFT's bins, lowest first).
Eigen::VectorXd log_spectrum(const Eigen::MatrixXd& signals);

/// \brief High-frequency content: the mean of X_k over the upper half of the bins.
double high_frequency_content(const Eigen::VectorXd& spectrum);

struct SpaceSpectrum {
  std::string space;
  int dim = 0;                 ///< the space's dimension (state and action each)
  Eigen::VectorXd spectrum;    ///< X_k, lowest frequency first
  double hfc = 0;
};

struct FrequencyAnalysis {
  std::string task;
  int num_demos = 0;
  long samples = 0;            ///< N: recorded steps of all demonstrations together
  std::vector<SpaceSpectrum> spaces;
};

/// \brief Encodes every demonstration's robot state and action into each named
/// space, normalises each column to [-1, 1] as the policy sees it, concatenates
/// the demonstrations in time and takes log_spectrum of the state and action
/// columns together. The rotations are in `frame`.
FrequencyAnalysis analyse_dataset(const std::filesystem::path& dataset, const std::vector<std::string>& spaces,
                                  const robot::RobotModel& model,
                                  spaces::RotationFrame frame = spaces::kDefaultRotationFrame);

/// The files write_frequency_outputs writes into its folder.
struct FrequencyFiles {
  std::filesystem::path csv, json, heatmap;
};
FrequencyFiles frequency_files(const std::filesystem::path& out_dir);

/// \brief Writes spectrum.csv (one row per space: name, then one column per
/// bin), hfc.json and heatmap.png into out_dir. Refuses to replace any of them
/// without `force`; each file is written under a temporary name and renamed.
FrequencyFiles write_frequency_outputs(const FrequencyAnalysis& analysis, const std::filesystem::path& out_dir,
                                       bool force);

}  // namespace lookat::analysis
