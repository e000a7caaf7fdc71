// One worker pool for the commands that run many DEM runs side by side (`sweep`,
// `chart dem-cost`): tasks handed out in order to the first free worker, the first failure
// stops the handing out, and the calling thread draws progress meanwhile.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace liquefy::cli {

// Runs work(task, slot) for task = 0..tasks-1 on min(workers, tasks) threads (slot: which
// worker, 0..workers-1, for per-worker progress). The first exception stops further tasks;
// the tasks already running finish, then it is rethrown here. tick(finished) runs on the
// calling thread about every `period` while tasks remain, never concurrently with itself.
inline void run_pool(std::size_t tasks, int workers,
                     const std::function<void(std::size_t task, std::size_t slot)>& work,
                     const std::function<void(std::size_t finished)>& tick,
                     std::chrono::milliseconds period = std::chrono::milliseconds(500)) {
  if (tasks == 0) return;
  const auto n =
      static_cast<std::size_t>(std::max(1, workers)) < tasks ? static_cast<std::size_t>(std::max(1, workers)) : tasks;
  std::mutex m;
  std::condition_variable cv;
  std::size_t finished = 0;  // under m
  std::exception_ptr error;  // under m: the first failure
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  auto worker = [&](std::size_t slot) {
    for (std::size_t i; !stop && (i = next++) < tasks;) {
      try {
        work(i, slot);
      } catch (...) {
        std::lock_guard lock(m);
        if (!error) error = std::current_exception();
        stop = true;
      }
      std::lock_guard lock(m);
      ++finished;
      cv.notify_all();
    }
    std::lock_guard lock(m);
    cv.notify_all();
  };
  std::vector<std::thread> pool;
  pool.reserve(n);
  for (std::size_t w = 0; w < n; ++w) pool.emplace_back(worker, w);
  {
    std::unique_lock lock(m);
    while (finished < tasks && !stop) {
      cv.wait_for(lock, period);
      const std::size_t done = finished;
      lock.unlock();
      if (tick) tick(done);
      lock.lock();
    }
  }
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace liquefy::cli
