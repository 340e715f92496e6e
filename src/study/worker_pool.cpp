// The study's cells side by side on a few threads (worker_pool.h).
#include "study/worker_pool.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace lookat::study {

void run_in_pool(int workers, std::size_t items, const std::function<void(std::size_t)>& work) {
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false}, interrupted{false};
  std::mutex mutex;  // guards error
  std::string error;
  std::vector<std::thread> pool;
  for (int w = 0; w < std::max(1, workers); ++w) {
    pool.emplace_back([&] {
      for (std::size_t i; !failed && !interrupted && (i = next++) < items;) {
        try {
          work(i);
        } catch (const Interrupted&) {
          interrupted = true;
        } catch (const std::exception& e) {
          const std::lock_guard lock(mutex);
          if (!failed.exchange(true)) error = e.what();
        }
      }
    });
  }
  for (auto& t : pool) t.join();
  if (failed) throw std::runtime_error(error);
  if (interrupted) throw Interrupted{};
}

}  // namespace lookat::study
