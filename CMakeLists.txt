cmake_minimum_required(VERSION 3.22)
project(vtmotion VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(VTMOTION_WERROR "Treat warnings as errors" OFF)
option(VTMOTION_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(VTMOTION_BUILD_TESTS "Build the tests" ON)
option(VTMOTION_BUILD_BENCH "Build the benchmarks" ON)
option(VTMOTION_BUILD_FUZZ "Build libFuzzer targets (clang only)" OFF)
option(VTMOTION_PYTHON "Build the Python module (python/, pybind11), importable from <build>/python" OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(fmt REQUIRED)
find_package(TinyGLTF REQUIRED)  # Debian libtinygltf-dev: glTF 2.0 output (src/io/gltf_writer.cpp)

# -Wno-restrict: GCC 12 false positive on "literal" + std::string (GCC bug 105329).
set(VTMOTION_WARNINGS -Wall -Wextra -Wpedantic -Wshadow=local -Wno-maybe-uninitialized -Wno-restrict)
if(VTMOTION_WERROR)
  list(APPEND VTMOTION_WARNINGS -Werror)
endif()
if(VTMOTION_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # Eigen switches to its own offset-storing aligned malloc under ASan (__SANITIZE_ADDRESS__), while
  # Debian's libceres was built without it: a block allocated in our code and freed inside Ceres is then
  # a bad free. glibc and ASan both return 16-byte aligned blocks, so Eigen can use plain malloc.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

# Library: everything under src/ except the command-line tool.
file(GLOB_RECURSE VTMOTION_LIB_SOURCES CONFIGURE_DEPENDS src/*.cpp)
list(FILTER VTMOTION_LIB_SOURCES EXCLUDE REGEX "/src/cli/")
add_library(vtmotion ${VTMOTION_LIB_SOURCES})
add_library(vtmotion::vtmotion ALIAS vtmotion)
target_include_directories(vtmotion PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                     PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(vtmotion PUBLIC Eigen3::Eigen Ceres::ceres Threads::Threads PRIVATE nlohmann_json::nlohmann_json fmt::fmt TinyGLTF::TinyGLTF)
target_compile_options(vtmotion PRIVATE ${VTMOTION_WARNINGS})
target_compile_definitions(vtmotion PUBLIC VTMOTION_VERSION="${PROJECT_VERSION}")
target_compile_definitions(vtmotion PRIVATE VTMOTION_SOURCE_CONSTRAINTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/constraints")

if(VTMOTION_PYTHON)
  # The module is a shared object that links the library in.
  set_target_properties(vtmotion PROPERTIES POSITION_INDEPENDENT_CODE ON)
endif()

# Command-line tool: one file per subcommand.
file(GLOB VTMOTION_CLI_SOURCES CONFIGURE_DEPENDS src/cli/*.cpp)
add_executable(vtmotion_cli ${VTMOTION_CLI_SOURCES})
set_target_properties(vtmotion_cli PROPERTIES OUTPUT_NAME vtmotion)
target_link_libraries(vtmotion_cli PRIVATE vtmotion CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt)
target_compile_options(vtmotion_cli PRIVATE ${VTMOTION_WARNINGS})
target_include_directories(vtmotion_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)

set(VTMOTION_SHARED_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared" CACHE PATH "The shared data folder (tests skip without it)")

if(VTMOTION_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  file(GLOB VTMOTION_TEST_SOURCES CONFIGURE_DEPENDS tests/*.cpp)
  add_executable(vtmotion_tests ${VTMOTION_TEST_SOURCES})
  target_link_libraries(vtmotion_tests PRIVATE vtmotion GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json TinyGLTF::TinyGLTF)
  target_include_directories(vtmotion_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_compile_options(vtmotion_tests PRIVATE ${VTMOTION_WARNINGS})
  target_compile_definitions(vtmotion_tests PRIVATE
    VTMOTION_SHARED_DIR="${VTMOTION_SHARED_DIR}"
    VTMOTION_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
    VTMOTION_CLI="$<TARGET_FILE:vtmotion_cli>")
  add_dependencies(vtmotion_tests vtmotion_cli)
  gtest_discover_tests(vtmotion_tests DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 900)
endif()

if(VTMOTION_PYTHON)
  add_subdirectory(python)
endif()

if(VTMOTION_BUILD_BENCH)
  find_package(benchmark QUIET)
  find_library(ASSIMP_LIB assimp)
  if(benchmark_FOUND)
    file(GLOB VTMOTION_BENCH_SOURCES CONFIGURE_DEPENDS bench/*.cpp)
    foreach(src ${VTMOTION_BENCH_SOURCES})
      get_filename_component(name ${src} NAME_WE)
      add_executable(${name} ${src})
      target_link_libraries(${name} PRIVATE vtmotion benchmark::benchmark)
      if(ASSIMP_LIB)
        target_link_libraries(${name} PRIVATE ${ASSIMP_LIB})
        target_compile_definitions(${name} PRIVATE VTMOTION_HAVE_ASSIMP=1)
      endif()
      target_compile_definitions(${name} PRIVATE VTMOTION_SHARED_DIR="${VTMOTION_SHARED_DIR}" VTMOTION_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
    endforeach()
  endif()
endif()

if(VTMOTION_BUILD_FUZZ)
  file(GLOB VTMOTION_FUZZ_SOURCES CONFIGURE_DEPENDS fuzz/*.cpp)
  foreach(src ${VTMOTION_FUZZ_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE vtmotion)
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  endforeach()
endif()
