# Tests of the learned policy (model/). Each model/foo.cc has foo_test.cc.
set(_model_tests
  checkpoint_test
  ddpm_test
  edm_test
  flow_matching_test
  layers_test
  mlp_denoiser_test
  normalizer_test
  policy_config_test
  policy_test
  scheduler_test
)
foreach(_t ${_model_tests})
  sgad_add_catch_test(sgad_model_${_t} SOURCES ${_t}.cc
                      LIBS sgad_model sgad_training sgad_robomimic HDF5::HDF5)
endforeach()
add_subdirectory(kernels)
