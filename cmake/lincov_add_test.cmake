# lincov_add_test(DIR NAME) (DIR e.g. models or lincov/engine) builds tests/DIR/NAME_test.cc into one executable and registers it
# with CTest under DIR/NAME. Tests run from the source tree root so they can read configs/.
find_package(GTest REQUIRED)
function(lincov_add_test dir name)
  string(REPLACE "/" "_" target "${dir}_${name}_test")
  add_executable(${target} ${CMAKE_SOURCE_DIR}/tests/${dir}/${name}_test.cc)
  target_link_libraries(${target} PRIVATE lincov_test_util GTest::gtest_main lincov_warnings)
  add_test(NAME ${dir}/${name} COMMAND ${target} WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(${dir}/${name} PROPERTIES ENVIRONMENT "LINCOV_BINARY=$<TARGET_FILE:lincov>")
endfunction()
