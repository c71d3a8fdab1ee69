# impact numerics: end stops, windowed peak force, per-part contact law, landing, rest
dr_add_test(test_endstop ${CMAKE_CURRENT_SOURCE_DIR}/test_endstop.c droprig_core)
dr_add_test(test_impact ${CMAKE_CURRENT_SOURCE_DIR}/test_impact.c droprig_core)
# contact that keeps symmetry: level landings on box faces, rims, lying cylinders stay level
dr_add_test(test_contact_symmetry ${CMAKE_CURRENT_SOURCE_DIR}/test_contact_symmetry.c droprig_core)
# located touchdowns: the roll rate after a bounce is continuous, converged, and as an RK4 gives
dr_add_test(test_touchdown ${CMAKE_CURRENT_SOURCE_DIR}/test_touchdown.c droprig_core)
# the energy audit: quiet on an undamped bounce, catches 1 % injected
dr_add_test(test_audit ${CMAKE_CURRENT_SOURCE_DIR}/test_audit.c droprig_core)
# landing detection and tip-over on a paired campaign (Debian's python3 with h5py)
find_program(DR_IMPACT_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
add_test(NAME landing_tipover COMMAND ${DR_IMPACT_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/landing_tipover.py
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(landing_tipover PROPERTIES TIMEOUT 300 ENVIRONMENT
  "DROPRIG_SOURCE_DIR=${PROJECT_SOURCE_DIR};DROPRIG_BIN=$<TARGET_FILE:droprig>")
