file(GLOB batch_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cc)
carbench_add_test(test_batch SOURCES ${batch_tests} DEPS carbench::batch)
