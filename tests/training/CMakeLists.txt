# Tests of training (training/). Each training/foo.cc has foo_test.cc.
sgad_add_catch_tests(sgad_training_
  TESTS
    adamw_test
    dataset_test
    demo_loader_test
    ema_test
    trainer_test
  LIBS sgad_training sgad_model sgad_robomimic HDF5::HDF5)
# Trains four toy policies: tens of seconds, so labelled slow.
sgad_add_catch_test(sgad_training_multimodal_test SOURCES multimodal_test.cc
                    LIBS sgad_training sgad_model LABELS slow)
