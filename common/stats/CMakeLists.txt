# sgad_stats: summary statistics of repeated trials (means and rates with 95% intervals).
add_library(sgad_stats stats.cc)
target_include_directories(sgad_stats PUBLIC ${PROJECT_SOURCE_DIR})
