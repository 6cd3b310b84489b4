# Tests of the learned policy (model/). Each model/foo.cc has foo_test.cc.
sgad_add_catch_tests(sgad_model_
  TESTS
    checkpoint_test
    ddpm_test
    edm_test
    flow_matching_test
    inpainting_test
    layers_test
    mlp_denoiser_test
    normalizer_test
    policy_config_test
    policy_test
    scheduler_test
    unet_denoiser_test
  LIBS sgad_model sgad_training sgad_robomimic HDF5::HDF5)
add_subdirectory(kernels)
