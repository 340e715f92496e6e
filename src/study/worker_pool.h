// The study's cells side by side: a few threads, each taking the next item
// until none is left, a stage fails or the study is asked to stop.
#pragma once

#include <cstddef>
#include <functional>

namespace lookat::study {

/// Thrown by a stage when the study was asked to stop: the study stops,
/// keeping what is finished, and says it was interrupted.
struct Interrupted {};

/// \brief Runs work(i) for every i in [0, items) on `workers` threads, in
/// order of i as threads come free. After the first failure or Interrupted no
/// new item starts; the running ones finish. Then rethrows: a failure as
/// std::runtime_error with its message (the first one's), else Interrupted.
void run_in_pool(int workers, std::size_t items, const std::function<void(std::size_t)>& work);

}  // namespace lookat::study
