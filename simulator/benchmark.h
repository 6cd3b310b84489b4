#pragma once

// Simulation throughput measurement, for `sgad-bench sim`.

#include <cstdint>
#include <string>

namespace sgad {

/// Throughput of one task on the calling thread.
struct SimBenchmarkResult {
  std::string task;             ///< registry name
  int64_t control_steps = 0;    ///< control steps timed
  double steps_per_s = 0.0;     ///< control steps per wall-clock second
  double realtime_factor = 0.0; ///< simulated seconds per wall-clock second

  /// {"bench": "sim", "task", "steps_per_s", "realtime_factor", "control_steps"}.
  std::string Json() const;
};

/// Steps task `task` for `control_steps` control steps with seeded uniformly random
/// in-bounds actions (resetting whenever an episode ends) and times it with a steady
/// clock. Throws for an unknown task or control_steps < 1. Not thread-safe per task
/// (each call builds its own task).
SimBenchmarkResult BenchmarkTask(const std::string& task, int64_t control_steps, uint64_t seed = 1);

}  // namespace sgad
