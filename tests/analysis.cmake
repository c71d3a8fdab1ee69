# analysis module: plots (PNG via cairo)
dr_add_test(test_plot ${CMAKE_CURRENT_SOURCE_DIR}/test_plot.c droprig_report)
# the test releases fontconfig's process-wide caches at exit so that LeakSanitizer
# (DROPRIG_SANITIZE) reports only our own leaks; libfontconfig-dev comes with cairo's
pkg_check_modules(FONTCONFIG REQUIRED IMPORTED_TARGET fontconfig)
target_link_libraries(test_plot PRIVATE PkgConfig::FONTCONFIG)
include(${CMAKE_CURRENT_SOURCE_DIR}/analysis_report.cmake)
# the report's outcomes as montecarlo/outcomes.h defines them (tip-over undetermined, labels)
dr_add_test(test_report_outcomes ${CMAKE_CURRENT_SOURCE_DIR}/test_report_outcomes.c droprig_report)
target_link_libraries(test_report_outcomes PRIVATE PkgConfig::FONTCONFIG)
# droprig bench --figures: the README's scaling figures and bench.csv
dr_add_test(test_bench_fig ${CMAKE_CURRENT_SOURCE_DIR}/test_bench_fig.c droprig_report)
target_link_libraries(test_bench_fig PRIVATE PkgConfig::FONTCONFIG)
