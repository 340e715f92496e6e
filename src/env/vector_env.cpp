// Several environments stepped together in threads (vector_env.h).
#include "env/vector_env.h"

#include <algorithm>
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>

namespace lookat::env {

// Environment i is always stepped, and destroyed, by worker thread i %
// threads, which lives as long as the VectorEnv: a World's GL context stays
// current on the one thread that renders it.
struct VectorEnv::Impl {
  std::vector<std::unique_ptr<Env>> envs;
  std::vector<std::uint64_t> seeds;
  std::vector<bool> ended, started;

  std::vector<std::thread> workers;
  std::mutex mutex;
  std::condition_variable work_ready, work_done;
  std::function<void(size_t)> job;
  std::uint64_t generation = 0;
  int pending = 0;
  bool quit = false;
  std::exception_ptr error;

  void start(int threads) {
    for (int t = 0; t < threads; ++t) {
      workers.emplace_back([this, t, threads] {
        std::uint64_t seen = 0;
        for (;;) {
          {
            std::unique_lock lock(mutex);
            work_ready.wait(lock, [&] { return quit || generation != seen; });
            if (quit) return;
            seen = generation;
          }
          for (size_t i = static_cast<size_t>(t); i < envs.size(); i += static_cast<size_t>(threads)) {
            try {
              job(i);
            } catch (...) {
              const std::lock_guard lock(mutex);
              if (!error) error = std::current_exception();
            }
          }
          const std::lock_guard lock(mutex);
          if (--pending == 0) work_done.notify_all();
        }
      });
    }
  }

  // work(i) for every environment, on the workers; the first error is rethrown.
  void for_each(const std::function<void(size_t)>& work) {
    std::unique_lock lock(mutex);
    job = work;
    error = nullptr;
    pending = static_cast<int>(workers.size());
    ++generation;
    work_ready.notify_all();
    work_done.wait(lock, [&] { return pending == 0; });
    if (error) std::rethrow_exception(error);
  }

  ~Impl() {
    try {
      for_each([this](size_t i) { envs[i].reset(); });  // each World's GL goes where it was made current
    } catch (...) {
    }
    {
      const std::lock_guard lock(mutex);
      quit = true;
    }
    work_ready.notify_all();
    for (auto& w : workers) w.join();
  }
};

VectorEnv::VectorEnv(const EnvOptions& options, int num_envs, int threads) : impl_(std::make_unique<Impl>()) {
  if (num_envs < 1) throw std::invalid_argument("num_envs must be at least 1, got " + std::to_string(num_envs));
  if (threads < 0) throw std::invalid_argument("threads must be 0 (one per core) or more");
  for (int i = 0; i < num_envs; ++i) impl_->envs.push_back(std::make_unique<Env>(options));
  impl_->seeds.assign(static_cast<size_t>(num_envs), 0);
  impl_->ended.assign(static_cast<size_t>(num_envs), false);
  impl_->started.assign(static_cast<size_t>(num_envs), false);
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  impl_->start(std::min(threads > 0 ? threads : cores, num_envs));
}

VectorEnv::~VectorEnv() = default;

std::vector<EnvStep> VectorEnv::reset(const std::vector<std::uint64_t>& seeds) {
  Impl& s = *impl_;
  if (seeds.size() != s.envs.size()) {
    throw std::invalid_argument("reset needs one seed per environment: " + std::to_string(s.envs.size()) + ", got " +
                                std::to_string(seeds.size()));
  }
  std::vector<EnvStep> out(s.envs.size());
  s.for_each([&](size_t i) {
    s.seeds[i] = seeds[i];
    out[i] = s.envs[i]->reset(seeds[i]);
    s.ended[i] = false;
    s.started[i] = true;
  });
  return out;
}

std::vector<EnvStep> VectorEnv::step(const std::vector<Eigen::VectorXd>& actions) {
  Impl& s = *impl_;
  if (actions.size() != s.envs.size()) {
    throw std::invalid_argument("step needs one action per environment: " + std::to_string(s.envs.size()) + ", got " +
                                std::to_string(actions.size()));
  }
  if (!std::all_of(s.started.begin(), s.started.end(), [](bool b) { return b; })) {
    throw std::logic_error("step() needs reset() first");
  }
  std::vector<EnvStep> out(s.envs.size());
  s.for_each([&](size_t i) {
    if (s.ended[i]) {
      s.seeds[i] += s.envs.size();
      out[i] = s.envs[i]->reset(s.seeds[i]);
      s.ended[i] = false;
      return;
    }
    out[i] = s.envs[i]->step(actions[i]);
    s.ended[i] = out[i].terminated || out[i].truncated;
  });
  return out;
}

int VectorEnv::num_envs() const { return static_cast<int>(impl_->envs.size()); }
const std::vector<std::uint64_t>& VectorEnv::seeds() const { return impl_->seeds; }
const Env& VectorEnv::env(int i) const { return *impl_->envs.at(static_cast<size_t>(i)); }

}  // namespace lookat::env
