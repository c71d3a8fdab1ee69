# droprig_mc: campaign driver, dispersions, sampling, HDF5 log, statistics
file(GLOB DR_MC_C CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_library(droprig_mc STATIC ${DR_MC_C})
target_include_directories(droprig_mc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(droprig_mc PUBLIC droprig_core PkgConfig::HDF5 OpenMP::OpenMP_C ${MATH_LIB})
