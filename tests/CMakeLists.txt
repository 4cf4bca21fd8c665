# One test per concept, named as the file pair it tests (tests/DIR/NAME_test.cc).
add_library(lincov_test_util STATIC test_util.cc)
target_link_libraries(lincov_test_util PUBLIC lincov::core GTest::gtest)
target_include_directories(lincov_test_util PUBLIC ${PROJECT_SOURCE_DIR})

lincov_add_test(models time_scales)
