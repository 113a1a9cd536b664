# libFuzzer targets (clang only): configure with the "fuzz" preset (CMakePresets.json), which
# instruments the whole build with -fsanitize=fuzzer-no-link,address,undefined; each target
# adds libFuzzer's main. scripts/fuzz.sh builds and runs them on corpus/<target>/.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "RELUME_FUZZ needs clang (CC=clang CXX=clang++ or the fuzz preset)")
endif()
file(GLOB RELUME_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cc)
foreach(src ${RELUME_FUZZ_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE relume_core)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
