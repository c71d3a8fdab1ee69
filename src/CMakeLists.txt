# droprig_core: spec/config, rig model, Bullet shim, trial stepping, loads, metrics.
file(GLOB DR_CORE_C CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
file(GLOB DR_CORE_CXX CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/physics/*.cpp)
list(APPEND DR_CORE_CXX ${CMAKE_CURRENT_SOURCE_DIR}/urdf_shim.cpp) # liburdfdom: only this file includes it
add_library(droprig_core STATIC ${DR_CORE_C} ${DR_CORE_CXX})
# include/: the public headers (<droprig/...>), what an outside program compiles against; the
# source dir stays PUBLIC too for the layers above (internal headers, tests/layers.sh)
target_include_directories(droprig_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                           $<INSTALL_INTERFACE:include> ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(droprig_core PUBLIC DR_VERSION_STRING="${PROJECT_VERSION}")
# Bullet is private: only src/physics/*.cpp includes its headers
target_link_libraries(droprig_core PRIVATE PkgConfig::BULLET PkgConfig::URDFDOM PUBLIC PkgConfig::YAML ${MATH_LIB})
set_source_files_properties(${DR_CORE_CXX} PROPERTIES COMPILE_OPTIONS "-Wno-pedantic")
# droprig_film (src/film/): the film library on top of droprig_core and droprig_render
add_subdirectory(film)
