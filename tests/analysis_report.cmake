# analysis module: campaign report (markdown, html, csv, figures) and `droprig report`
dr_add_test(test_report ${CMAKE_CURRENT_SOURCE_DIR}/test_report.c droprig_report)
# the CLI checks run the droprig binary ($DROPRIG_BIN): build it before the test runs. Its
# filmstrips (section 8) need EGL; without it the test checks the "not rendered" sentence instead
add_dependencies(test_report droprig)
set_tests_properties(test_report PROPERTIES TIMEOUT 600)
# releases fontconfig's process-wide caches at exit (LeakSanitizer, as test_plot does)
target_link_libraries(test_report PRIVATE PkgConfig::FONTCONFIG)
