#include "simulator/benchmark.h"

#include <chrono>
#include <random>
#include <stdexcept>

#include "common/json/json.h"
#include "simulator/registry.h"

namespace sgad {

std::string SimBenchmarkResult::Json() const {
  return JsonLine(sgad::Json{{"bench", "sim"},
                             {"task", task},
                             {"steps_per_s", RoundTo(steps_per_s, 1)},
                             {"realtime_factor", RoundTo(realtime_factor, 2)},
                             {"control_steps", control_steps}});
}

SimBenchmarkResult BenchmarkTask(const std::string& task_name, int64_t control_steps, uint64_t seed) {
  if (control_steps < 1) throw std::invalid_argument("BenchmarkTask: control_steps must be >= 1");
  std::unique_ptr<Task> task = MakeTask(task_name);
  std::mt19937_64 rng(seed);
  const Eigen::VectorXd low = task->ActionLow(), high = task->ActionHigh();
  Eigen::VectorXd action(low.size());
  uint64_t episode = seed;
  task->Reset(episode);
  const auto start = std::chrono::steady_clock::now();
  for (int64_t i = 0; i < control_steps; ++i) {
    for (Eigen::Index k = 0; k < action.size(); ++k) {
      action[k] = std::uniform_real_distribution<double>(low[k], high[k])(rng);
    }
    task->Step(action);
    if (task->Done()) task->Reset(++episode);
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  SimBenchmarkResult r;
  r.task = task_name;
  r.control_steps = control_steps;
  r.steps_per_s = static_cast<double>(control_steps) / seconds;
  r.realtime_factor = r.steps_per_s / task->ControlHz();
  return r;
}

}  // namespace sgad
