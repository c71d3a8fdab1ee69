# Campaign driver tests: dispersions (in process), then the droprig binary end to end:
# determinism, shards + merge, replay, summary, LHS (test_campaign), kill -9 / Ctrl-C +
# --resume (test_campaign_resume), bad input -> exit 2 and nothing written (test_campaign_errors),
# campaign keys read back from the stored texts; files written by main resume and merge
# (test_campaign_stored); -o "", FIFOs, stale temporaries, the sweep lock and full disk, a flat dry
# run (test_campaign_edges).
dr_add_test(test_dispersion ${CMAKE_CURRENT_SOURCE_DIR}/test_dispersion.c droprig_mc)
foreach(t test_campaign test_campaign_resume test_campaign_errors test_campaign_stored test_campaign_edges)
  dr_add_test(${t} ${CMAKE_CURRENT_SOURCE_DIR}/${t}.c droprig_mc)
  add_dependencies(${t} droprig) # they run the binary
  set_tests_properties(${t} PROPERTIES TIMEOUT 120)
endforeach()
# crash safety: kill -9 at every write (strace fault injection), signals, full disk
foreach(t test_campaign_killpoints)
  dr_add_test(${t} ${CMAKE_CURRENT_SOURCE_DIR}/${t}.c droprig_mc)
  add_dependencies(${t} droprig)
  # ~20 s of CPU; the cap is for a loaded machine
  set_tests_properties(${t} PROPERTIES TIMEOUT 240 SKIP_RETURN_CODE 77)
endforeach()
# hostile config files: each exits 2 within 5 s without a crash (also in the sanitizer build)
add_test(NAME test_config_fuzz COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_config_fuzz.sh)
set_tests_properties(test_config_fuzz PROPERTIES TIMEOUT 300 ENVIRONMENT
  "DROPRIG_SOURCE_DIR=${PROJECT_SOURCE_DIR};DROPRIG_BIN=$<TARGET_FILE:droprig>")
foreach(t test_campaign_signals test_campaign_fulldisk)
  dr_add_test(${t} ${CMAKE_CURRENT_SOURCE_DIR}/${t}.c droprig_mc)
  add_dependencies(${t} droprig)
  set_tests_properties(${t} PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77)
endforeach()
# report written to DIR.tmp-PID, then moved: a failed report leaves the old one
dr_add_test(test_report_staging ${CMAKE_CURRENT_SOURCE_DIR}/test_report_staging.c droprig_mc)
add_dependencies(test_report_staging droprig)
set_tests_properties(test_report_staging PROPERTIES TIMEOUT 120)
# peak RSS of N and 4N short trials (droprig children): < 1 kB per extra trial (~15 s on a free core)
dr_add_test(test_campaign_memory ${CMAKE_CURRENT_SOURCE_DIR}/test_campaign_memory.c droprig_mc)
add_dependencies(test_campaign_memory droprig)
set_tests_properties(test_campaign_memory PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77)
# the hostile corpus (tests/hostile/): forged HDF5 files and damaged journals against every
# command that reads them: exit 2 within seconds naming the file, nothing written, no crash
add_executable(make_hostile ${CMAKE_CURRENT_SOURCE_DIR}/hostile/make_hostile.c)
target_link_libraries(make_hostile PRIVATE droprig_mc PkgConfig::HDF5) # writes foreign files
add_test(NAME test_hostile COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/hostile/run_hostile.sh)
set_tests_properties(test_hostile PROPERTIES TIMEOUT 300 ENVIRONMENT
  "DROPRIG_SOURCE_DIR=${PROJECT_SOURCE_DIR};DROPRIG_BIN=$<TARGET_FILE:droprig>;DROPRIG_BUILD_DIR=$<TARGET_FILE_DIR:make_hostile>;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan_fontconfig.supp:print_suppressions=0")
