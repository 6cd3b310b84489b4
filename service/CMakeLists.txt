# sgad_policy: the diffusion-policy learning core (networks, schedulers, training,
# checkpoints, inference). It knows nothing of LCM; the service adapters wrap it.
find_package(OpenMP REQUIRED COMPONENTS CXX)

add_library(sgad_policy
  adamw.cc
  checkpoint.cc
  dataset.cc
  ddpm.cc
  demo_loader.cc
  edm.cc
  ema.cc
  flow_matching.cc
  learner.cc
  mlp_denoiser.cc
  normalizer.cc
  parameters.cc
  policy.cc
  policy_bench.cc
  policy_config.cc
  scheduler.cc
  trainer.cc
)
target_include_directories(sgad_policy PUBLIC ${PROJECT_SOURCE_DIR})
# Parallelism is explicit (batch shards in Learner and Policy); Eigen's own GEMM threading
# would nest inside it and stalls badly when the cores are shared.
target_compile_definitions(sgad_policy PUBLIC EIGEN_DONT_PARALLELIZE)
target_link_libraries(sgad_policy
  PUBLIC sgad_config Eigen3::Eigen OpenMP::OpenMP_CXX
  PRIVATE sgad_robomimic HDF5::HDF5 fmt::fmt)

# Inference-time samplers, the service core, and its LCM node: one library each.
add_subdirectory(samplers)
add_subdirectory(server)
add_subdirectory(lcm)
