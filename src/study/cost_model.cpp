// What each stage of a study costs, for progress and its ETA (cost_model.h).
#include "study/cost_model.h"

#include <cmath>

#include "policy/config.h"

namespace lookat::study {
namespace {

// In seconds on the 2-core development machine with two cells side by side:
// the privileged constants fitted to the privileged study's logs, the image
// factors to the cpu image study's first cells (2026-12-15, an AVX2-only CPU:
// 276 s per 1000 steps of 64 samples, 4.3 ms a sample; 50 rollouts in
// 106-148 s).
constexpr double kCollectSecondsPerDemo = 0.5;     // an expert demonstration with small images
constexpr double kCollectSecondsPerDemo96 = 2.0;   // with 96-pixel images (the cpu study: 1.7-2.2 s)
constexpr double kTrainSecondsPerSample = 1.3e-3;  // one training sample (a window) in privileged state
constexpr double kImageSampleFactor = 3.3;         // an image sample (encoder, images in the batch) against that
constexpr double kEvalSecondsPerRollout = 0.6;     // one closed-loop rollout in privileged state
constexpr double kImageRolloutFactor = 4.0;        // an image rollout (ego renders, encoder) against that
constexpr long kEstimatedStepsPerDemo = 300;       // before the dataset exists

}  // namespace

double CostModel::collect(const std::string& task, bool given_dataset) const {
  if (given_dataset) return 0.0;
  const double pixels = std::pow(config_.image_size / 96.0, 2);  // rendering grows with the image's pixels
  const double per_demo = kCollectSecondsPerDemo + (kCollectSecondsPerDemo96 - kCollectSecondsPerDemo) * pixels;
  return per_demo * config_.demos_for(task);
}

double CostModel::training_samples(const std::string& task, long dataset_steps) const {
  const long windows = dataset_steps > 0 ? dataset_steps : kEstimatedStepsPerDemo * config_.demos_for(task);
  return static_cast<double>(policy::steps_per_epoch(policy_, windows)) * policy_.batch_size * config_.epochs_for(task);
}

double CostModel::train(const std::string& task, long dataset_steps) const {
  const double per_sample = kTrainSecondsPerSample * (image_mode() ? kImageSampleFactor : 1.0);
  return per_sample * training_samples(task, dataset_steps);
}

double CostModel::eval(int rollouts) const {
  return kEvalSecondsPerRollout * (image_mode() ? kImageRolloutFactor : 1.0) * rollouts;
}

}  // namespace lookat::study
