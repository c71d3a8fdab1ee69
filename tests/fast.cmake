# fast trials (issue 13): the event-driven stepping against a fine-stepped reference
dr_add_test(test_fast ${CMAKE_CURRENT_SOURCE_DIR}/test_fast.c droprig_core)
if(NOT DROPRIG_SANITIZE)  # the sanitizers bring their own allocator
  dr_add_test(test_noalloc ${CMAKE_CURRENT_SOURCE_DIR}/test_noalloc.c droprig_core)
endif()
# paired campaign against the fine-stepped reference: retention and tip-over trial by trial
find_program(DR_FAST_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
add_test(NAME fast_paired COMMAND ${DR_FAST_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/fast_paired.py
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(fast_paired PROPERTIES TIMEOUT 300 ENVIRONMENT
  "DROPRIG_SOURCE_DIR=${PROJECT_SOURCE_DIR};DROPRIG_BIN=$<TARGET_FILE:droprig>")
dr_add_test(test_reuse ${CMAKE_CURRENT_SOURCE_DIR}/test_reuse.c droprig_core)
# the oracle for the physics (issue 28): results against tests/golden/trial_kinds.csv
dr_add_test(test_golden ${CMAKE_CURRENT_SOURCE_DIR}/test_golden.c droprig_core)
add_test(NAME golden_campaign COMMAND ${DR_FAST_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/golden_campaign.py
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(golden_campaign PROPERTIES TIMEOUT 120 ENVIRONMENT
  "DROPRIG_SOURCE_DIR=${PROJECT_SOURCE_DIR};DROPRIG_BIN=$<TARGET_FILE:droprig>")
# `droprig campaign --floor` (issue 27): the flips between dt and dt / 2 in /summary/floor and the report
add_test(NAME campaign_floor COMMAND ${DR_FAST_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/campaign_floor.py
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(campaign_floor PROPERTIES TIMEOUT 120 ENVIRONMENT
  "DROPRIG_SOURCE_DIR=${PROJECT_SOURCE_DIR};DROPRIG_BIN=$<TARGET_FILE:droprig>")
