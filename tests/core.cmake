# core tests: physics against analytic values, configuration, CLI behaviour
dr_add_test(test_drop ${CMAKE_CURRENT_SOURCE_DIR}/test_drop.c droprig_core)
dr_add_test(test_vacuum ${CMAKE_CURRENT_SOURCE_DIR}/test_vacuum.c droprig_core)
dr_add_test(test_aero ${CMAKE_CURRENT_SOURCE_DIR}/test_aero.c droprig_core)
dr_add_test(test_pivot ${CMAKE_CURRENT_SOURCE_DIR}/test_pivot.c droprig_core)
dr_add_test(test_rig ${CMAKE_CURRENT_SOURCE_DIR}/test_rig.c droprig_core)
dr_add_test(test_cli ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.c droprig_core)
add_dependencies(test_cli droprig)
dr_add_test(test_contact ${CMAKE_CURRENT_SOURCE_DIR}/test_contact.c droprig_core)
