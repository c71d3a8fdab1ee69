file(GLOB DR_CLI_C CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_executable(droprig ${DR_CLI_C})
target_link_libraries(droprig PRIVATE droprig_core droprig_mc droprig_report droprig_render droprig_film OpenMP::OpenMP_C)
