# droprig fit: calibration to measured drop traces (montecarlo/fit*.c), synthetic traces made by droprig itself
dr_add_test(test_fit ${CMAKE_CURRENT_SOURCE_DIR}/test_fit.c droprig_mc droprig_core)
add_dependencies(test_fit droprig)
