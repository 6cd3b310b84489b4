# Infrastructure shared by every component, one library per folder:
#   check/      sgad_check      SGAD_THROW_UNLESS and SGAD_DEMAND (header only)
#   config/     sgad_config     strict layered YAML configs and their command-line options
#   hdf5/       sgad_hdf5       RAII handles over HDF5: typed attributes and datasets
#   isolate/    sgad_isolate    parsers of untrusted files run in a child process
#   json/       sgad_json       JSON lines through nlohmann-json (header only)
#   transport/  sgad_transport  the only code that talks to LCM
#   robomimic/  sgad_robomimic  robomimic-format HDF5 datasets and logs
#   stats/      sgad_stats      means and rates of repeated trials with 95% intervals
#   pool/       sgad_pool       persistent worker threads for fork-join jobs (spin, then sleep)
#   messages/   sgad_messages   LCM types <-> plain message structs (sgad_message_types: the
#                               plain structs alone, header only)
add_subdirectory(check)
add_subdirectory(config)
add_subdirectory(hdf5)
add_subdirectory(isolate)
add_subdirectory(json)
add_subdirectory(transport)
add_subdirectory(robomimic)
add_subdirectory(stats)
add_subdirectory(pool)
add_subdirectory(messages)
