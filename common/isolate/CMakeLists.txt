# sgad_isolate: runs a parser of untrusted files in a forked child process and carries
# its result back as bounded bytes (RunIsolated, ByteWriter, ByteReader).
add_library(sgad_isolate isolate.cc)
target_include_directories(sgad_isolate PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sgad_isolate PRIVATE fmt::fmt)
