find_package(GTest REQUIRED)
include(GoogleTest)

# Every *_test.cc under tests/ is one test binary; each test case is one CTest test.
file(GLOB_RECURSE RELUME_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(src ${RELUME_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src} ${CMAKE_CURRENT_SOURCE_DIR}/test_paths.cc
                 ${CMAKE_CURRENT_SOURCE_DIR}/stage_runner.cc)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE relume_core GTest::gtest_main)
  # GCC 12 reports -Wrestrict false positives inside std::string concatenation (GCC PR 105329).
  target_compile_options(${name} PRIVATE -Wno-restrict)
  target_compile_definitions(${name} PRIVATE
    RELUME_SOURCE_DIR="${CMAKE_SOURCE_DIR}" RELUME_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()
