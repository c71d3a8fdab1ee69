# droprig_report: campaign report (markdown, html, csv) and cairo plots
file(GLOB DR_REPORT_C CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_library(droprig_report STATIC ${DR_REPORT_C})
target_include_directories(droprig_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(droprig_report PUBLIC droprig_mc PkgConfig::CAIRO PkgConfig::PNG ${MATH_LIB})
