// Diffusion Policy's training windows and the stream of batches over them.
// Internal to policy.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <map>
#include <vector>

#include "policy/config.h"
#include "policy/corpus.h"

namespace lookat::policy {

/// A window on the policy's clock (policy/clock.h): it covers `horizon` policy
/// steps, its first n_obs_steps being the observations and all of them the
/// action chunk. Windows start at every control step between
/// PolicyClock::first_window_start() and last_window_start(); steps outside the
/// episode repeat its first or last frame (PolicyClock::padded).
struct Window {
  long episode_begin, episode_end, start;
};
std::vector<Window> make_windows(const Corpus& corpus, const PolicyConfig& config);

/// One sample of the stream: which window, and the key of its random draws.
struct SampleRef {
  long window = 0;
  std::uint64_t key = 0;
};

/// The training samples in order: pass after pass over the windows, each pass
/// a permutation seeded by (seed, pass); the i-th sample of the stream is the
/// same for any batch size or number of ranks, and so are its draws (keyed by
/// seed, pass and window). Step s of batch size B takes samples [s B, (s+1) B).
class SampleStream {
 public:
  SampleStream(long windows, int seed);
  SampleRef at(long index);

 private:
  long windows_;
  int seed_;
  std::map<long, std::vector<long>> passes_;  // the permutations in use
};

struct Batch {
  torch::Tensor images, states, actions;  ///< images undefined without images
  std::vector<std::uint64_t> keys;        ///< one per sample
};

/// \brief The samples [first, first + count) of the stream as tensors;
/// states_n and actions_n are the corpus rows, normalised.
Batch gather(const Corpus& corpus, const torch::Tensor& states_n, const torch::Tensor& actions_n,
             const std::vector<Window>& windows, SampleStream& stream, long first, long count,
             const PolicyConfig& config);

}  // namespace lookat::policy
