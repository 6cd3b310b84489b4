# sgad_simulator: MuJoCo tasks (one folder per task under tasks/), their scripted experts,
# perturbations and the task registry. No LCM here: the LCM process wraps this library.

# Embeds a text file as `extern const char <symbol>[]` in namespace sgad::internal.
function(sgad_embed_text symbol input output)
  file(READ ${input} _text)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${input})
  file(CONFIGURE OUTPUT ${output} CONTENT
"// Generated from ${input}; do not edit.
namespace sgad::internal {
extern const char ${symbol}[];
const char ${symbol}[] = R\"sgad_embed(${_text})sgad_embed\";
}  // namespace sgad::internal
" @ONLY)
endfunction()

# MJCF models embedded in the library (symbol, file under this folder).
set(_embedded_models
  kBlockPushModelXml tasks/block_push/block_push.xml
  kFloatingGripperActuatorsXml models/floating_gripper_actuators.xml
  kFloatingGripperBodyXml models/floating_gripper_body.xml
  kKitchenModelXml tasks/kitchen/kitchen.xml
  kLiftModelXml tasks/lift/lift.xml
  kPushTModelXml tasks/push_t/push_t.xml
  kSquareModelXml tasks/square/square.xml)
set(_embedded_sources)
while(_embedded_models)
  list(POP_FRONT _embedded_models _symbol _file)
  get_filename_component(_stem ${_file} NAME_WE)
  sgad_embed_text(${_symbol} ${CMAKE_CURRENT_SOURCE_DIR}/${_file}
                  ${CMAKE_CURRENT_BINARY_DIR}/embedded/${_stem}_xml.cc)
  list(APPEND _embedded_sources ${CMAKE_CURRENT_BINARY_DIR}/embedded/${_stem}_xml.cc)
endwhile()

# sgad_task_catalog: the one list of task names and their drift targets; no MuJoCo.
add_library(sgad_task_catalog task_catalog.cc)
target_include_directories(sgad_task_catalog PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sgad_task_catalog PRIVATE sgad_check fmt::fmt)

# sgad_sim_config: the simulator's config structs (task_config.h, lcm/sim_node_config.h),
# header only; no MuJoCo, Eigen or LCM.
add_library(sgad_sim_config INTERFACE)
target_include_directories(sgad_sim_config INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(sgad_sim_config INTERFACE sgad_config)

add_library(sgad_simulator
  benchmark.cc
  demos.cc
  floating_gripper.cc
  mujoco_model.cc
  perturbation.cc
  polygon.cc
  registry.cc
  task.cc
  tasks/block_push/block_push.cc
  tasks/block_push/block_push_expert.cc
  tasks/kitchen/kitchen.cc
  tasks/kitchen/kitchen_expert.cc
  tasks/lift/lift.cc
  tasks/lift/lift_expert.cc
  tasks/push_t/push_t.cc
  tasks/push_t/push_t_expert.cc
  tasks/square/square.cc
  tasks/square/square_expert.cc
  ${_embedded_sources})
target_include_directories(sgad_simulator PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sgad_simulator PUBLIC mujoco::mujoco Eigen3::Eigen sgad_config sgad_json sgad_sim_config
                      sgad_task_catalog sgad_robomimic PRIVATE sgad_check sgad_stats fmt::fmt spdlog::spdlog)

# The LCM process around the library.
add_subdirectory(lcm)

sgad_add_executable(sgad-sim main.cc)
target_link_libraries(sgad-sim PRIVATE sgad_sim_lcm sgad_simulator sgad_config CLI11::CLI11 fmt::fmt spdlog::spdlog)
