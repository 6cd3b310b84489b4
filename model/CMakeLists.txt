# sgad_model: the learned policy, for inference: denoiser networks and their layers,
# the noise schedulers, the normalizer, checkpoints and the batched sampling of chunks.
# It knows nothing of LCM or of training.
find_package(OpenMP REQUIRED COMPONENTS CXX)
add_subdirectory(kernels)

add_library(sgad_model
  checkpoint.cc
  ddpm.cc
  edm.cc
  flow_matching.cc
  mlp_denoiser.cc
  normalizer.cc
  parameters.cc
  policy.cc
  inpainting.cc
  policy_config.cc
  scheduler.cc
  unet_denoiser.cc
)
target_include_directories(sgad_model PUBLIC ${PROJECT_SOURCE_DIR})
# Parallelism is explicit (batch shards in Learner and Policy); Eigen's own GEMM threading
# would nest inside it and stalls badly when the cores are shared.
target_compile_definitions(sgad_model PUBLIC EIGEN_DONT_PARALLELIZE)
target_link_libraries(sgad_model
  PUBLIC sgad_config sgad_kernels Eigen3::Eigen OpenMP::OpenMP_CXX
  PUBLIC sgad_isolate PRIVATE sgad_hdf5 sgad_pool fmt::fmt)
