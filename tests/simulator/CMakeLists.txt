# Tests of sgad_simulator; they mirror simulator/ (tasks/<name>/ included).
sgad_add_catch_test(sgad_simulator_test
  SOURCES
    benchmark_test.cc
    configs_test.cc
    floating_gripper_test.cc
    mujoco_model_test.cc
    perturbation_test.cc
    polygon_test.cc
    registry_test.cc
    demos_test.cc
    tasks/block_push/block_push_test.cc
    tasks/block_push/block_push_expert_test.cc
    tasks/kitchen/kitchen_test.cc
    tasks/kitchen/kitchen_expert_test.cc
    tasks/lift/lift_test.cc
    tasks/lift/lift_expert_test.cc
    tasks/push_t/push_t_test.cc
    tasks/push_t/push_t_expert_test.cc
    tasks/square/square_test.cc
    tasks/square/square_expert_test.cc
  LIBS sgad_simulator sgad_robomimic spdlog::spdlog)

add_subdirectory(lcm)
