cmake_minimum_required(VERSION 3.25)
project(droprig VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "build type" FORCE)
endif()
# -O3 for the optimised builds: the step loop's small vector math vectorises (paper-table3
# trials 11 % faster here); -ffp-contract=off and no fast-math keep IEEE results, and the trial
# table of a 20-trial paper-table3 campaign is bit-identical to -O2's
foreach(lang C CXX)
  foreach(cfg RELWITHDEBINFO RELEASE)
    string(REPLACE "-O2" "-O3" CMAKE_${lang}_FLAGS_${cfg} "${CMAKE_${lang}_FLAGS_${cfg}}")
  endforeach()
endforeach()

option(DROPRIG_SANITIZE "build with address+undefined sanitizers" OFF)
option(DROPRIG_WERROR "treat warnings as errors" OFF)
option(DROPRIG_MPI "campaign --mpi over MPI ranks (Open MPI: libopenmpi-dev openmpi-bin)" OFF)

# strict, explicit flags; no fused multiply-add so results do not depend on contraction
add_compile_options(-Wall -Wextra -Wpedantic -ffp-contract=off)
# C: every non-static function has a prototype in a header (file-local ones are static)
add_compile_options($<$<COMPILE_LANGUAGE:C>:-Wmissing-prototypes>)
if(DROPRIG_WERROR)
  add_compile_options(-Werror)
endif()
if(DROPRIG_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet)
pkg_check_modules(YAML REQUIRED IMPORTED_TARGET yaml-0.1)
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)  # rig.urdf: src/urdf_shim.cpp only
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET hdf5)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
pkg_check_modules(PNG REQUIRED IMPORTED_TARGET libpng)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
pkg_check_modules(GLES REQUIRED IMPORTED_TARGET glesv2)
pkg_check_modules(GSL REQUIRED IMPORTED_TARGET gsl)  # droprig fit: Levenberg-Marquardt (libgsl-dev)
find_package(OpenMP REQUIRED COMPONENTS C)
find_library(MATH_LIB m REQUIRED)
if(DROPRIG_MPI)
  find_package(MPI REQUIRED COMPONENTS C)  # rank 0 gathers and writes: serial HDF5 stays
endif()

enable_testing()

add_subdirectory(src)          # droprig_core (model, rig, physics shim, trial)
add_subdirectory(src/render)   # droprig_render (EGL headless renderer)
add_subdirectory(montecarlo)   # droprig_mc (campaign driver, HDF5 log)
target_link_libraries(droprig_mc PRIVATE PkgConfig::GSL)  # montecarlo/fit*.c: droprig fit (Levenberg-Marquardt)
add_subdirectory(analysis)     # droprig_report (report, plots)
add_subdirectory(src/cli)      # the droprig executable
add_subdirectory(tests)

# install: the binary, the scenario/campaign files, the paper data and a man page made
# from the help texts (`droprig --help` and each `droprig COMMAND --help`) at build time
include(GNUInstallDirs)
add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/droprig.1
  COMMAND ${CMAKE_SOURCE_DIR}/scripts/manpage.sh $<TARGET_FILE:droprig> ${CMAKE_BINARY_DIR}/droprig.1
  DEPENDS droprig ${CMAKE_SOURCE_DIR}/scripts/manpage.sh VERBATIM)
add_custom_target(droprig_man ALL DEPENDS ${CMAKE_BINARY_DIR}/droprig.1)
install(TARGETS droprig RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY config/ DESTINATION ${CMAKE_INSTALL_DATADIR}/droprig/config)
install(DIRECTORY data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/droprig/data)
install(FILES ${CMAKE_BINARY_DIR}/droprig.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
# the library's public headers (include/droprig/: errors, spec, model, trial, campaign and the
# umbrella droprig.h); the internal headers are not installed
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")
