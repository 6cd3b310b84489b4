# sgad_samplers: Self-GAD guidance and the sampling baselines over the policy core.
add_library(sgad_samplers overlap.cc guidance.cc selection.cc sampler.cc registry.cc
  random_sampler.cc ema_sampler.cc coherence_sampler.cc contrast_sampler.cc bid_sampler.cc
  warmstart_sampler.cc selfgad_sampler.cc realtime.cc rtc_sampler.cc)
target_include_directories(sgad_samplers PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sgad_samplers PUBLIC sgad_model sgad_pool sgad_config Eigen3::Eigen PRIVATE fmt::fmt)
