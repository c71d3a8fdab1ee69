# droprig_render: headless EGL rendering, PNG round trip, overlay, filmstrip
dr_add_test(test_render ${CMAKE_CURRENT_SOURCE_DIR}/test_render.c droprig_render)
include(${CMAKE_CURRENT_SOURCE_DIR}/render_cli.cmake)
