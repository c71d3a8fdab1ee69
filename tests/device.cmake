# device tests: stage drive, IMU, estimator, controller (fast, no physics)
dr_add_test(test_device ${CMAKE_CURRENT_SOURCE_DIR}/test_device.c droprig_core)
