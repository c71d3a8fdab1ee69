# droprig_mc: campaign driver, dispersions, sampling, HDF5 log, statistics
file(GLOB DR_MC_C CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_library(droprig_mc STATIC ${DR_MC_C})
# the public campaign API is include/droprig/campaign.h
target_include_directories(droprig_mc PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                           $<INSTALL_INTERFACE:include> ${CMAKE_CURRENT_SOURCE_DIR})
# HDF5 is PRIVATE: its headers reach montecarlo/ only (h5util.c helpers, h5log.c writes, h5read.c
# reads; tests/mc_layer.sh checks no other file there uses it), so an
# include of hdf5.h anywhere else fails to compile; the two tests that craft foreign files
# with the raw API link it themselves
target_link_libraries(droprig_mc PUBLIC droprig_core OpenMP::OpenMP_C ${MATH_LIB} PRIVATE PkgConfig::HDF5)
if(DROPRIG_MPI) # mpi_campaign.c: campaign --mpi (without it, a stub that refuses --mpi)
  target_link_libraries(droprig_mc PUBLIC MPI::MPI_C)
  target_compile_definitions(droprig_mc PRIVATE DROPRIG_HAVE_MPI=1)
endif()
