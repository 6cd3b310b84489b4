# sgad_training: training a diffusion policy from robomimic-format demonstrations
# (datasets, the learner's loss and gradient, AdamW, EMA, the trainer loop with resumable
# checkpoints).
find_package(OpenMP REQUIRED COMPONENTS CXX)

add_library(sgad_training
  adamw.cc
  dataset.cc
  demo_loader.cc
  ema.cc
  learner.cc
  trainer.cc
)
target_include_directories(sgad_training PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sgad_training
  PUBLIC sgad_model sgad_config Eigen3::Eigen OpenMP::OpenMP_CXX
  PRIVATE sgad_robomimic sgad_isolate fmt::fmt)
