# sanitize.cmake: the tests of scripts/test.sh's sanitizer pass (label `sanitize`): the hostile
# corpus (test_hostile) and the YAML fuzz corpus (test_config_fuzz) against an ASan+UBSan
# droprig (-DDROPRIG_SANITIZE=ON, build-asan/). Every run must still exit 2 (0 for the
# resumable cases), name the file, write nothing and never crash. In a sanitizer build any
# sanitizer report fails the pass: ASan and LeakSanitizer stop at the first report
# (halt_on_error) with exit 86 and write it to sanitizer-reports/asan.PID; UBSan stops at the
# first report (-fno-sanitize-recover=undefined, halt_on_error) with exit 87, report on stderr
# (GCC's UBSan ignores log_path beside ASan). The scripts check every run's exit status, and
# sanitize_reports (the fixture's cleanup) fails on any file in sanitizer-reports/, so a report
# from a run whose status a script does not check fails too. Known leaks: lsan_fontconfig.supp.
# A fragment puts another test in the pass by giving it the label (its executables must then be
# among the targets test.sh's sanitize_pass builds); this file gives every such test the
# sanitizer options and the report check.
foreach(t test_hostile test_config_fuzz)
  if(TEST ${t})
    set_property(TEST ${t} APPEND PROPERTY LABELS sanitize)
  endif()
endforeach()
get_property(dr_all_tests DIRECTORY PROPERTY TESTS)
set(DR_SANITIZE_TESTS "")
foreach(t ${dr_all_tests})
  get_property(labels TEST ${t} PROPERTY LABELS)
  if("sanitize" IN_LIST labels)
    list(APPEND DR_SANITIZE_TESTS ${t})
  endif()
endforeach()
if(DROPRIG_SANITIZE)
  set(DR_SANITIZE_REPORTS ${CMAKE_CURRENT_BINARY_DIR}/sanitizer-reports)
  add_test(NAME sanitize_reports_clear COMMAND sh -c "rm -rf \"$1\" && mkdir -p \"$1\"" sh ${DR_SANITIZE_REPORTS})
  add_test(NAME sanitize_reports COMMAND sh -c
    "n=$(ls -A \"$1\" | wc -l); [ \"$n\" -eq 0 ] && echo 'no sanitizer reports' && exit 0; \
     echo \"$n sanitizer reports in $1 (the first 3 follow):\"; \
     for f in $(ls \"$1\" | head -n 3); do head -n 40 \"$1/$f\"; done; exit 1" sh ${DR_SANITIZE_REPORTS})
  set_tests_properties(sanitize_reports_clear PROPERTIES LABELS sanitize FIXTURES_SETUP dr_sanitize)
  set_tests_properties(sanitize_reports PROPERTIES LABELS sanitize FIXTURES_CLEANUP dr_sanitize)
  foreach(t ${DR_SANITIZE_TESTS})
    set_property(TEST ${t} APPEND PROPERTY FIXTURES_REQUIRED dr_sanitize)
    set_property(TEST ${t} APPEND PROPERTY ENVIRONMENT
      "ASAN_OPTIONS=halt_on_error=1:abort_on_error=0:detect_leaks=1:exitcode=86:log_path=${DR_SANITIZE_REPORTS}/asan"
      "UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1:exitcode=87")
  endforeach()
endif()
