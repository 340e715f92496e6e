#include "policy/batches.h"

#include <algorithm>
#include <numeric>
#include <random>

#include "policy/clock.h"

namespace lookat::policy {
namespace {

// splitmix64's finaliser: a well-mixed 64-bit key from a few integers.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

std::uint64_t key_of(int seed, long pass, long window) {
  return mix(mix(mix(static_cast<std::uint64_t>(seed)) ^ static_cast<std::uint64_t>(pass)) ^
             static_cast<std::uint64_t>(window));
}

// The corpus row of the window's k-th policy step, `delay` control steps later.
long row_at(const Window& w, const PolicyClock& clock, int k, long delay = 0) {
  return w.episode_begin + PolicyClock::padded(w.start + clock.offset(k) + delay, w.episode_end - w.episode_begin);
}

}  // namespace

std::vector<Window> make_windows(const Corpus& c, const PolicyConfig& config) {
  std::vector<Window> windows;
  const PolicyClock clock(config);
  for (const auto& [begin, end] : c.episodes) {
    for (long start = clock.first_window_start(); start <= clock.last_window_start(end - begin); ++start) {
      windows.push_back({begin, end, start});
    }
  }
  return windows;
}

SampleStream::SampleStream(long windows, int seed) : windows_(windows), seed_(seed) {}

SampleRef SampleStream::at(long index) {
  const long pass = index / windows_;
  auto found = passes_.find(pass);
  if (found == passes_.end()) {
    while (!passes_.empty() && passes_.begin()->first < pass) passes_.erase(passes_.begin());  // the stream moves on
    std::vector<long> order(windows_);
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), std::mt19937_64(key_of(seed_, pass, -1)));
    found = passes_.emplace(pass, std::move(order)).first;
  }
  const long window = found->second[index % windows_];
  return {window, key_of(seed_, pass, window)};
}

Batch gather(const Corpus& c, const torch::Tensor& states_n, const torch::Tensor& actions_n,
             const std::vector<Window>& windows, SampleStream& stream, long first, long count,
             const PolicyConfig& config) {
  std::vector<long> obs_rows, action_rows;
  const PolicyClock clock(config);
  Batch b;
  for (long i = first; i < first + count; ++i) {
    const SampleRef sample = stream.at(i);
    b.keys.push_back(sample.key);
    const Window& w = windows[sample.window];
    for (int k = 0; k < config.n_obs_steps; ++k) obs_rows.push_back(row_at(w, clock, k));
    for (int k = 0; k < config.horizon; ++k) action_rows.push_back(row_at(w, clock, k, clock.action_delay()));
  }
  const torch::Tensor obs_index = torch::tensor(obs_rows, torch::kLong);
  const torch::Tensor action_index = torch::tensor(action_rows, torch::kLong);
  b.states = states_n.index_select(0, obs_index).view({count, config.n_obs_steps, -1});
  b.actions = actions_n.index_select(0, action_index).view({count, config.horizon, -1});
  if (c.images.defined()) {
    b.images = c.images.index_select(0, obs_index).view({count, config.n_obs_steps, c.image_height, c.image_width, 3});
  }
  return b;
}

}  // namespace lookat::policy
