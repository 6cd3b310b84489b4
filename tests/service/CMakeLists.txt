# Tests of the policy learning core (service/). Each service/foo.cc has foo_test.cc.
set(_service_tests
  adamw_test
  checkpoint_test
  dataset_test
  ddpm_test
  edm_test
  ema_test
  flow_matching_test
  layers_test
  mlp_denoiser_test
  normalizer_test
  policy_bench_test
  policy_config_test
  policy_test
  scheduler_test
  trainer_test
)
foreach(_t ${_service_tests})
  sgad_add_catch_test(sgad_service_${_t} SOURCES ${_t}.cc LIBS sgad_policy sgad_robomimic HDF5::HDF5)
endforeach()
# Trains four toy policies: tens of seconds, so labelled slow.
sgad_add_catch_test(sgad_service_multimodal_test SOURCES multimodal_test.cc LIBS sgad_policy
                    LABELS slow)

add_subdirectory(samplers)
add_subdirectory(server)
add_subdirectory(lcm)
