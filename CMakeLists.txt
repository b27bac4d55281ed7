cmake_minimum_required(VERSION 3.20)
project(neuromech VERSION 0.1.0 LANGUAGES CXX)

# Debian's Simbody 3.7 is compiled without NDEBUG and its headers change class layouts when it is
# defined, so the NDEBUG macro must never reach a translation unit here. We replace CMake's default
# per-configuration flags (which add it) with our own.
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DEIGEN_NO_DEBUG" CACHE STRING "" FORCE)
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O2 -g -DEIGEN_NO_DEBUG" CACHE STRING "" FORCE)
set(CMAKE_CXX_FLAGS_MINSIZEREL "-Os -DEIGEN_NO_DEBUG" CACHE STRING "" FORCE)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(NEUROMECH_BUILD_TESTS "Build the GoogleTest suite" OFF)
option(NEUROMECH_BUILD_PYTHON "Build the pybind11 extension neuromech._core" ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Simbody 3.7 REQUIRED)
find_package(pugixml REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)

# The core library: every source under cpp/src, one concept per file.
file(GLOB_RECURSE NEUROMECH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src/*.cpp)
add_library(neuromech_core STATIC ${NEUROMECH_SOURCES})
target_include_directories(neuromech_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cpp/include)
target_include_directories(neuromech_core SYSTEM PUBLIC ${Simbody_INCLUDE_DIR})
target_link_libraries(neuromech_core PUBLIC Eigen3::Eigen ${Simbody_LIBRARIES} pugixml::pugixml
                                            PkgConfig::IPOPT)
target_compile_options(neuromech_core PRIVATE -Wall -Wextra -Wno-unused-parameter)

# Guard: fail the configure step if anything injected NDEBUG into the flags we use.
foreach(flags CMAKE_CXX_FLAGS CMAKE_CXX_FLAGS_${CMAKE_BUILD_TYPE})
  string(TOUPPER "${flags}" _f)
  if("${${_f}}" MATCHES "NDEBUG")
    message(FATAL_ERROR "${_f} defines NDEBUG; Debian's Simbody headers must not see it (see README).")
  endif()
endforeach()

if(NEUROMECH_BUILD_PYTHON)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  file(GLOB NEUROMECH_BINDINGS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/bindings/*.cpp)
  pybind11_add_module(_core ${NEUROMECH_BINDINGS})
  target_link_libraries(_core PRIVATE neuromech_core)
  target_compile_options(_core PRIVATE -Wall -Wextra -Wno-unused-parameter)
  install(TARGETS _core DESTINATION neuromech)
  # The default model's cited tables (python/neuromech/default_model finds them here when installed).
  install(DIRECTORY data/default_model DESTINATION neuromech/data)
endif()

if(NEUROMECH_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  file(GLOB_RECURSE NEUROMECH_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/cpp/*.cpp)
  add_executable(neuromech_tests ${NEUROMECH_TESTS})
  target_link_libraries(neuromech_tests PRIVATE neuromech_core GTest::gtest GTest::gtest_main)
  target_compile_definitions(neuromech_tests PRIVATE
    NEUROMECH_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  include(GoogleTest)
  gtest_discover_tests(neuromech_tests DISCOVERY_TIMEOUT 60)
endif()
