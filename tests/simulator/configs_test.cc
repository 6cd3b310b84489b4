// Every task config shipped in configs/tasks/ loads strictly and builds its task.

#include <filesystem>
#include <string>

#include <catch2/catch.hpp>

#include "common/config/config.h"
#include "simulator/registry.h"

namespace sgad {
namespace {

TEST_CASE("Shipped task configs load and build their tasks", "[configs]") {
  const std::filesystem::path dir = std::filesystem::path(SGAD_SOURCE_DIR) / "configs" / "tasks";
  REQUIRE(std::filesystem::is_directory(dir));
  const std::vector<std::string> names = TaskNames();
  int checked = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".yaml") continue;
    const std::string stem = entry.path().stem().string();
    // File names are "<task>.yaml" or "<task>_<variant>.yaml"; pick the longest task prefix.
    std::string task;
    for (const std::string& n : names) {
      if (stem.rfind(n, 0) == 0 && n.size() > task.size()) task = n;
    }
    INFO(entry.path().string());
    REQUIRE_FALSE(task.empty());
    const TaskConfig config = LoadConfig<TaskConfig>(entry.path().string());
    std::unique_ptr<Task> t = MakeTask(task, config);
    t->Reset(0);
    CHECK(t->Observation().size() == t->ObservationSize());
    ++checked;
  }
  CHECK(checked >= static_cast<int>(names.size()));
}

}  // namespace
}  // namespace sgad
