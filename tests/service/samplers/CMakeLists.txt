sgad_add_catch_test(samplers_test
  SOURCES overlap_test.cc guidance_test.cc selection_test.cc sampler_test.cc registry_test.cc
          realtime_test.cc
  LIBS sgad_samplers sgad_training)
# Trains a toy policy first: tens of seconds, so labelled slow.
sgad_add_catch_test(samplers_toy_test SOURCES multimodal_sampler_test.cc
                    LIBS sgad_samplers sgad_training LABELS slow)
