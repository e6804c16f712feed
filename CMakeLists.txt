cmake_minimum_required(VERSION 3.18...3.31)

if(DEFINED SKBUILD_PROJECT_NAME)
  project(${SKBUILD_PROJECT_NAME} VERSION ${SKBUILD_PROJECT_VERSION} LANGUAGES CXX)
else()
  project(cvs_embedded VERSION 0.1.0 LANGUAGES CXX)
endif()

# ---------------------------------------------------------------------------
# Options (see docs and DESIGN.md §2)
# ---------------------------------------------------------------------------
option(CVS_WITH_OPENCV "Build the OpenCV backend of the vision core (host only)" ON)
option(CVS_BUILD_PYTHON "Build the nanobind extension cvs_embedded._core" OFF)
option(CVS_BUILD_TESTS "Build the C++ unit tests (ctest)" ${PROJECT_IS_TOP_LEVEL})
option(CVS_BUILD_FIRMWARE_SIM "Build the hand firmware simulator" ON)
option(CVS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

if(DEFINED SKBUILD_PROJECT_NAME)
  set(CVS_BUILD_PYTHON ON)
  set(CVS_BUILD_TESTS OFF)
endif()
if(CMAKE_CROSSCOMPILING)
  set(CVS_WITH_OPENCV OFF)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

if(CVS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

if(CVS_BUILD_TESTS)
  enable_testing()
endif()

# Cross builds (cmake/toolchains): Eigen and doctest headers from the build machine.
include(cmake/CrossHostHeaders.cmake)

add_subdirectory(core)

if(CVS_BUILD_FIRMWARE_SIM AND NOT CMAKE_CROSSCOMPILING AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/firmware_sim/CMakeLists.txt)
  add_subdirectory(firmware_sim)
endif()

if(CVS_BUILD_PYTHON)
  add_subdirectory(bindings)
endif()

# The embedded test firmware (firmware/, docs/embedded.md): host, Cortex-M7 and aarch64 builds.
option(CVS_BUILD_EMBEDDED "Build the embedded test firmware and its emulated comparison" ${PROJECT_IS_TOP_LEVEL})
if(CVS_BUILD_EMBEDDED AND NOT DEFINED SKBUILD_PROJECT_NAME AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/firmware/CMakeLists.txt)
  enable_testing()
  add_subdirectory(firmware)
endif()
