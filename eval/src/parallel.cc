#include "otsv/eval/parallel.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>

#include "otsv/base/error.h"

namespace otsv::eval {

std::vector<std::string> RunTasks(std::size_t n, int jobs, const std::function<void(std::size_t)>& task,
                                  Progress* progress) {
  std::vector<std::string> errors(n);
  std::atomic<std::size_t> next{0};
  std::mutex progress_mutex;
  auto worker = [&] {
    for (std::size_t i = next++; i < n; i = next++) {
      try {
        task(i);
      } catch (const std::exception& e) {
        errors[i] = e.what();
        if (errors[i].empty()) errors[i] = "unknown error";
      }
      if (progress != nullptr) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        progress->Tick();
      }
    }
  };
  const std::size_t threads = std::min<std::size_t>(static_cast<std::size_t>(std::max(1, jobs)), n);
  std::vector<std::thread> pool;
  for (std::size_t j = 0; j < threads; ++j) pool.emplace_back(worker);
  for (std::thread& t : pool) t.join();
  return errors;
}

void RunTasksOrThrow(std::size_t n, int jobs, const std::function<void(std::size_t)>& task, Progress* progress,
                     const std::string& prefix) {
  for (const std::string& e : RunTasks(n, jobs, task, progress)) {
    if (!e.empty()) throw InputError(prefix + e);
  }
}

}  // namespace otsv::eval
