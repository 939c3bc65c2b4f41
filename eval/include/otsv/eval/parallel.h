#pragma once

// Trials in parallel (`--jobs N`): each task index once, on up to `jobs` threads, in any
// order; the results go where each task puts them (by index), so they do not depend on
// `jobs`.

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "otsv/base/progress.h"

namespace otsv::eval {

// Runs task(i) for every i in [0, n) on min(jobs, n) threads, ticking `progress` (may be
// null) after each. A task that throws does not stop the others; the returned vector holds
// each task's exception message (empty where it succeeded).
std::vector<std::string> RunTasks(std::size_t n, int jobs, const std::function<void(std::size_t)>& task,
                                  Progress* progress);

// RunTasks, then throws InputError(prefix + message) for the first failed task in index order
// (all tasks have run by then).
void RunTasksOrThrow(std::size_t n, int jobs, const std::function<void(std::size_t)>& task, Progress* progress,
                     const std::string& prefix = "");

}  // namespace otsv::eval
