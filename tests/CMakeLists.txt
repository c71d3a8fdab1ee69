# each module owns a fragment here, so tests are registered next to each other
# but edited independently. dr_add_test(NAME SOURCE LIBS...) builds and registers one.
function(dr_add_test name src)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${ARGN})
  add_test(NAME ${name} COMMAND ${name} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  # LSAN_OPTIONS matters only in sanitizer builds: fontconfig keeps process-wide caches that
  # droprig children (report, compare, render text) never free
  set_tests_properties(${name} PROPERTIES ENVIRONMENT
    "DROPRIG_SOURCE_DIR=${PROJECT_SOURCE_DIR};DROPRIG_BIN=$<TARGET_FILE:droprig>;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan_fontconfig.supp:print_suppressions=0")
endfunction()

# DR_SKIP_TEST_FRAGMENTS (developers only, e.g. "render;mc") leaves fragments out of a build
foreach(fragment core impact render mc analysis device study reduced fast gear mpi fit vehicle)
  if(NOT fragment IN_LIST DR_SKIP_TEST_FRAGMENTS)
    include(${fragment}.cmake OPTIONAL)
  endif()
endforeach()
# the `sanitize` label (scripts/test.sh's ASan+UBSan pass) and its sanitizer-report check
include(sanitize.cmake)
