# sgad_message_types: the plain message structs (messages.h), header only, no LCM.
add_library(sgad_message_types INTERFACE)
target_include_directories(sgad_message_types INTERFACE ${PROJECT_SOURCE_DIR})

# sgad_messages: the one translation between the LCM types and the plain structs, with
# the checks of what is decoded, and typed publish/subscribe of plain messages.
add_library(sgad_messages translate.cc)
target_include_directories(sgad_messages PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sgad_messages PUBLIC sgad_message_types sgad_transport sgad_lcmtypes
                      PRIVATE sgad_check fmt::fmt)
