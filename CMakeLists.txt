cmake_minimum_required(VERSION 3.20)
project(relume VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(RELUME_BUILD_TESTS "Build the test suite" ON)
option(RELUME_FUZZ "Build the libFuzzer targets in tests/fuzz (clang; see the fuzz preset)" OFF)

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(embree 3 REQUIRED)
find_package(OpenImageIO REQUIRED)
find_package(OpenMesh REQUIRED)
find_package(glm REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
find_package(TBB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(spdlog REQUIRED)
find_package(tomlplusplus 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(SQLite3 REQUIRED)

add_compile_options(-Wall -Wextra -Wno-unused-parameter)

# The library behind include/relume/: one .cc per header, depending downward only.
file(GLOB RELUME_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/pipeline/core/*.cc)
add_library(relume_core STATIC ${RELUME_CORE_SOURCES})
target_include_directories(relume_core PUBLIC ${CMAKE_SOURCE_DIR}/include)
target_compile_definitions(relume_core PUBLIC RELUME_VERSION="${PROJECT_VERSION}"
  GLM_FORCE_XYZW_ONLY)
target_link_libraries(relume_core PUBLIC
  Eigen3::Eigen Ceres::ceres embree OpenImageIO::OpenImageIO OpenMeshCore OpenMeshTools
  glm::glm ${OpenCV_LIBS} TBB::tbb CLI11::CLI11 nlohmann_json::nlohmann_json
  spdlog::spdlog tomlplusplus::tomlplusplus Threads::Threads SQLite::SQLite3)
target_include_directories(relume_core SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

# Stage executables: stages/<name>/main.cc -> relume_<name>.
file(GLOB RELUME_STAGE_DIRS RELATIVE ${CMAKE_SOURCE_DIR}/stages ${CMAKE_SOURCE_DIR}/stages/*)
foreach(stage ${RELUME_STAGE_DIRS})
  if(EXISTS ${CMAKE_SOURCE_DIR}/stages/${stage}/main.cc)
    file(GLOB stage_sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/stages/${stage}/*.cc)
    add_executable(relume_${stage} ${stage_sources})
    target_link_libraries(relume_${stage} PRIVATE relume_core)
  endif()
endforeach()

# The driver: `relume run|evaluate|relight|validate ...`.
file(GLOB RELUME_DRIVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/pipeline/driver/*.cc)
add_executable(relume ${RELUME_DRIVER_SOURCES})
target_link_libraries(relume PRIVATE relume_core)

file(GLOB RELUME_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/*.cc)
foreach(src ${RELUME_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE relume_core)
endforeach()

if(RELUME_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(RELUME_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
