#pragma once

// Test support: a Catch2 fixture that turns any MuJoCo warning into a test failure.

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <mujoco/mujoco.h>

#include "simulator/mujoco_model.h"

namespace sgad {

/// While alive, routes MuJoCo's warning and error hooks into this fixture: every warning
/// message is recorded and fails the test at teardown (unless ExpectWarnings() consumed
/// it); a MuJoCo error is fatal anyway (MuJoCo must not continue), so it is printed and
/// the test process aborts. CheckData() also fails on warning counters in an mjData.
/// Not thread-safe (the hooks are process-global); tests run serially.
class MujocoWarningFixture {
 public:
  MujocoWarningFixture() {
    Messages().clear();
    previous_warning_ = mju_user_warning;
    previous_error_ = mju_user_error;
    mju_user_warning = [](const char* msg) { Messages().emplace_back(msg); };
    mju_user_error = [](const char* msg) {
      std::fprintf(stderr, "MuJoCo error during test: %s\n", msg);
      std::abort();
    };
  }
  ~MujocoWarningFixture() {
    mju_user_warning = previous_warning_;
    mju_user_error = previous_error_;
    for (const std::string& m : Messages()) FAIL_CHECK("MuJoCo warning: " << m);
  }
  MujocoWarningFixture(const MujocoWarningFixture&) = delete;
  MujocoWarningFixture& operator=(const MujocoWarningFixture&) = delete;

  /// Fails the test if `data` has recorded any warning.
  static void CheckData(const mjData& data) {
    INFO("mjData warning counters");
    CHECK(WarningCount(data) == 0);
  }
  /// Returns and clears the warnings recorded so far (for tests that provoke one).
  static std::vector<std::string> ExpectWarnings() {
    std::vector<std::string> out;
    out.swap(Messages());
    return out;
  }

 private:
  static std::vector<std::string>& Messages() {
    static std::vector<std::string> messages;
    return messages;
  }
  void (*previous_warning_)(const char*) = nullptr;
  void (*previous_error_)(const char*) = nullptr;
};

}  // namespace sgad
