// What each stage of a study costs, in rough seconds, so that progress and
// its ETA weigh a training and a rollout as they are rather than as one stage
// each. Only the ETA depends on these numbers, never a result.
#pragma once

#include <map>
#include <string>

#include "policy/config.h"
#include "study/config.h"

namespace lookat::study {

class CostModel {
 public:
  /// Kept by reference: the study's configuration and its resolved policy settings.
  CostModel(const StudyConfig& config, const policy::PolicyConfig& policy) : config_(config), policy_(policy) {}

  /// \brief Collecting a task's demonstrations (0 for a dataset of one's own).
  double collect(const std::string& task, bool given_dataset) const;
  /// \brief Training one cell of the task, given the control steps of its
  /// dataset when known (0: not yet, an estimate per demonstration).
  double train(const std::string& task, long dataset_steps) const;
  /// \brief One evaluation of this many rollouts.
  double eval(int rollouts) const;
  /// \brief The samples a cell's training draws: its steps times the batch.
  double training_samples(const std::string& task, long dataset_steps) const;

 private:
  bool image_mode() const { return policy_.obs == policy::ObsMode::image; }
  const StudyConfig& config_;
  const policy::PolicyConfig& policy_;
};

}  // namespace lookat::study
