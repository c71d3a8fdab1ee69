# Monte Carlo module tests: counter-based RNG, campaign statistics, HDF5 campaign log.
dr_add_test(test_rng ${CMAKE_CURRENT_SOURCE_DIR}/test_rng.c droprig_core)
dr_add_test(test_stats ${CMAKE_CURRENT_SOURCE_DIR}/test_stats.c droprig_mc)
dr_add_test(test_h5log ${CMAKE_CURRENT_SOURCE_DIR}/test_h5log.c droprig_mc PkgConfig::HDF5) # writes a foreign file
include(${CMAKE_CURRENT_SOURCE_DIR}/mc_campaign.cmake)
# hdf5.h and the HDF5 helpers only in montecarlo's HDF5 layer (h5util.c, h5log.c, h5read.c)
add_test(NAME mc_layer COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mc_layer.sh ${PROJECT_SOURCE_DIR})
