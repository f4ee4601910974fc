// Executors run a study's runs on this machine (docs/architecture.md#parallel-and-distributed-runs): the
// thread executor runs N at a time. Runs over MPI ranks do not go through an Executor: run_study_mpi
// (studies/run/runner.hpp, mpi_runner.cpp) schedules them itself, and both write through the same ResultSink.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <thread>
#include <vector>

#include "studies/run/run_session.hpp"

namespace beamride::studies {

class Executor {
 public:
  virtual ~Executor() = default;
  // Calls job(task) for every task next() hands out, possibly concurrently, until next() has none.
  // job never throws (the runner records failures itself).
  virtual void execute(const std::function<std::optional<Task>()>& next,
                       const std::function<void(const Task&)>& job) = 0;
};

// Starts a thread running fn; throws (std::system_error, std::bad_alloc) when the system refuses, as
// std::thread does. The default is std::thread; tests pass one that refuses.
using ThreadStarter = std::function<std::thread(std::function<void()>)>;

// Runs `jobs` runs at once; when the system refuses a thread, it warns on stderr and goes on with
// the threads it has (at least the calling one).
std::unique_ptr<Executor> make_thread_executor(unsigned jobs, ThreadStarter start = {});

}  // namespace beamride::studies
