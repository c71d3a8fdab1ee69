# core tests: physics against analytic values, configuration, CLI behaviour
dr_add_test(test_drop ${CMAKE_CURRENT_SOURCE_DIR}/test_drop.c droprig_core)
dr_add_test(test_vacuum ${CMAKE_CURRENT_SOURCE_DIR}/test_vacuum.c droprig_core)
dr_add_test(test_coast ${CMAKE_CURRENT_SOURCE_DIR}/test_coast.c droprig_core)
dr_add_test(test_lock ${CMAKE_CURRENT_SOURCE_DIR}/test_lock.c droprig_core)
dr_add_test(test_aero ${CMAKE_CURRENT_SOURCE_DIR}/test_aero.c droprig_core)
dr_add_test(test_pivot ${CMAKE_CURRENT_SOURCE_DIR}/test_pivot.c droprig_core)
dr_add_test(test_rig ${CMAKE_CURRENT_SOURCE_DIR}/test_rig.c droprig_core)
dr_add_test(test_cli ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.c droprig_core)
add_dependencies(test_cli droprig)
# the YAML and --set hostile corpus (tests/hostile/yaml) against every command that reads a scenario
add_test(NAME test_hostile_yaml COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_hostile_yaml.sh)
set_tests_properties(test_hostile_yaml PROPERTIES TIMEOUT 600 ENVIRONMENT
  "DROPRIG_SOURCE_DIR=${PROJECT_SOURCE_DIR};DROPRIG_BIN=$<TARGET_FILE:droprig>")
find_package(Python3 COMPONENTS Interpreter REQUIRED)
# seeded random in-range values for every key: status ok or a refusal naming a key, never nan
add_test(NAME cli_config_random COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli_config_random.py)
set_tests_properties(cli_config_random PROPERTIES TIMEOUT 600 ENVIRONMENT
  "DROPRIG_SOURCE_DIR=${PROJECT_SOURCE_DIR};DROPRIG_BIN=$<TARGET_FILE:droprig>")
dr_add_test(test_contact ${CMAKE_CURRENT_SOURCE_DIR}/test_contact.c droprig_core)
dr_add_test(test_contact_overflow ${CMAKE_CURRENT_SOURCE_DIR}/test_contact_overflow.c droprig_core)
dr_add_test(test_assert ${CMAKE_CURRENT_SOURCE_DIR}/test_assert.c droprig_core)
dr_add_test(test_device_physics ${CMAKE_CURRENT_SOURCE_DIR}/test_device_physics.c droprig_core)
dr_add_test(test_spec_si ${CMAKE_CURRENT_SOURCE_DIR}/test_spec_si.c droprig_core)
# the include graph follows the README's layer picture
add_test(NAME layers COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/layers.sh ${PROJECT_SOURCE_DIR})
# each public header (include/droprig/) compiles alone as C11 (-Wall -Wextra -Wpedantic -Werror)
# and C++17 with only include/ on the path; a program on the public API alone runs a trial and a campaign
add_test(NAME layers_public_headers COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/public_headers.sh
         ${CMAKE_C_COMPILER} ${CMAKE_CXX_COMPILER} ${PROJECT_SOURCE_DIR}/include)
dr_add_test(test_public_api ${CMAKE_CURRENT_SOURCE_DIR}/test_public_api.c droprig_mc)
