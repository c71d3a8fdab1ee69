# vehicle tests: the frame as data (src/vehicle.h, src/urdf.h; docs/vehicles.md)
dr_add_test(test_vehicle ${CMAKE_CURRENT_SOURCE_DIR}/test_vehicle.c droprig_core)
add_dependencies(test_vehicle droprig)
