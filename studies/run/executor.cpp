#include "studies/run/executor.hpp"

#include <fmt/core.h>

#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace beamride::studies {

namespace {

class ThreadExecutor final : public Executor {
 public:
  ThreadExecutor(unsigned jobs, ThreadStarter start) : jobs_(jobs == 0 ? 1 : jobs), start_(std::move(start)) {
    if (!start_) start_ = [](std::function<void()> fn) { return std::thread(std::move(fn)); };
  }

  void execute(const std::function<std::optional<Task>()>& next,
               const std::function<void(const Task&)>& job) override {
    std::atomic<bool> failed{false};
    std::exception_ptr error;
    std::mutex error_mutex;
    auto worker = [&] {
      try {
        while (!failed.load()) {
          const auto task = next();
          if (!task) return;
          job(*task);
        }
      } catch (...) {  // job should not throw; if it does, stop handing out runs and rethrow after the join
        std::lock_guard lock(error_mutex);
        if (!error) error = std::current_exception();
        failed.store(true);
      }
    };
    std::vector<std::thread> threads;
    threads.reserve(jobs_);
    for (unsigned t = 1; t < jobs_; ++t) {
      try {
        threads.push_back(start_(worker));
      } catch (const std::exception& e) {
        // The system refused another thread (memory, limits): run on those we have.
        fmt::print(stderr, "warning: --jobs {}: only {} thread{} could be started ({}); running with {}\n",
                   jobs_, t, t == 1 ? "" : "s", e.what(), t);
        break;
      }
    }
    worker();
    for (auto& t : threads) t.join();
    if (error) std::rethrow_exception(error);
  }

 private:
  unsigned jobs_;
  ThreadStarter start_;
};

}  // namespace

std::unique_ptr<Executor> make_thread_executor(unsigned jobs, ThreadStarter start) {
  return std::make_unique<ThreadExecutor>(jobs, std::move(start));
}

}  // namespace beamride::studies
