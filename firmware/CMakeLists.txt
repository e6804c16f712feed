# Embedded test firmware: the portable core, the rules, the median, the EMG decoder and the state
# machine on the shared test vectors (tests/data/embedded), for
#   - the Cortex-M7 (cmake/toolchains/arm-none-eabi-cortex-m7.cmake; QEMU mps2-an500, semihosting),
#   - aarch64 Linux (cmake/toolchains/aarch64-linux-gnu.cmake; qemu-user),
#   - the host (the reference the emulated runs are compared with).
# In a cross build the host reference is built as an external project from this same directory
# (standalone mode below), with the build machine's compiler.
cmake_minimum_required(VERSION 3.20)

set(CVS_FW_STANDALONE OFF)
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  # standalone: the host reference of a cross build
  project(cvs_firmware_host LANGUAGES CXX)
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_CXX_EXTENSIONS OFF)
  if(NOT CMAKE_BUILD_TYPE)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  endif()
  set(CVS_FW_STANDALONE ON)
  add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/../core ${CMAKE_CURRENT_BINARY_DIR}/core)
endif()

set(CVS_REPO_DIR ${CMAKE_CURRENT_SOURCE_DIR}/..)
set(CVS_FW_PROFILES 160x120 320x240 CACHE STRING "Frame profiles (WIDTHxHEIGHT) of the test firmware")
if(NOT DEFINED CVS_EMBEDDED_PLATFORM)
  set(CVS_EMBEDDED_PLATFORM hosted)
endif()
find_package(Python3 3.11 REQUIRED COMPONENTS Interpreter)

if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
  # A bare-metal image is linked at its load address: position-independent code would only add a
  # GOT to relocate (and cost an indirection per global access).
  set(CMAKE_POSITION_INDEPENDENT_CODE OFF)
  set_target_properties(cvs_core PROPERTIES POSITION_INDEPENDENT_CODE OFF)
endif()

# ---- configuration defaults: the package's TOML compiled into a header -----------------------
get_target_property(_cvs_core_bin cvs_core BINARY_DIR)
set(CVS_DEFAULTS_TOML ${CVS_REPO_DIR}/python/cvs_embedded/data/defaults.toml)
set(CVS_DEFAULTS_HEADER ${_cvs_core_bin}/generated/cvs/defaults_generated.hpp)
set(_cvs_inc ${CVS_REPO_DIR}/core/include/cvs)
file(GLOB _cvs_config_py CONFIGURE_DEPENDS ${CVS_REPO_DIR}/python/cvs_embedded/config.py
     ${CVS_REPO_DIR}/python/cvs_embedded/*/params.py)
add_custom_command(
  OUTPUT ${CVS_DEFAULTS_HEADER}
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/tools/gen_defaults.py
          --toml ${CVS_DEFAULTS_TOML} --python-path ${CVS_REPO_DIR}/python --out ${CVS_DEFAULTS_HEADER}
          --struct vision:VisionConfig:${_cvs_inc}/vision_config.hpp
          --struct hand:HandGeometry:${_cvs_inc}/rules.hpp --struct rules:RuleFractions:${_cvs_inc}/rules.hpp
  DEPENDS ${CVS_DEFAULTS_TOML} ${CMAKE_CURRENT_SOURCE_DIR}/tools/gen_defaults.py ${_cvs_config_py}
          ${_cvs_inc}/vision_config.hpp ${_cvs_inc}/rules.hpp
  COMMENT "Compiling defaults.toml into cvs/defaults_generated.hpp"
  VERBATIM)
add_custom_target(cvs_defaults_header DEPENDS ${CVS_DEFAULTS_HEADER})

# ---- static workspace sizes, from the core's required_bytes() on the build machine ------------
set(CVS_FW_WORKSPACE_DIR ${CMAKE_CURRENT_BINARY_DIR}/workspace)
set(CVS_FW_WORKSPACE_HEADER ${CVS_FW_WORKSPACE_DIR}/cvs_fw/workspace_sizes.hpp)
if(NOT CMAKE_CROSSCOMPILING)
  add_executable(cvs_fw_workspace_size tools/workspace_size.cpp)
  target_link_libraries(cvs_fw_workspace_size PRIVATE cvs::core)
  set(_cvs_ws_tool $<TARGET_FILE:cvs_fw_workspace_size>)
  set(_cvs_ws_dep cvs_fw_workspace_size)
else()
  # the host half of a cross build: reference programs and build tools, built natively
  include(ExternalProject)
  if(POLICY CMP0225)
    cmake_policy(SET CMP0225 NEW)
  endif()
  set(CVS_FW_HOST_DIR ${CMAKE_CURRENT_BINARY_DIR}/host)
  set(_host_products ${CVS_FW_HOST_DIR}/cvs_fw_workspace_size)
  foreach(p IN LISTS CVS_FW_PROFILES)
    list(APPEND _host_products ${CVS_FW_HOST_DIR}/cvs_fw_selftest_${p})
  endforeach()
  string(REPLACE ";" "|" _profiles_arg "${CVS_FW_PROFILES}")
  ExternalProject_Add(cvs_fw_host
    SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}
    BINARY_DIR ${CVS_FW_HOST_DIR}
    LIST_SEPARATOR |
    CMAKE_ARGS -DCMAKE_BUILD_TYPE=Release -DCVS_EMBEDDED_PLATFORM=hosted -DCVS_FW_PROFILES=${_profiles_arg}
               -DCMAKE_RUNTIME_OUTPUT_DIRECTORY=${CVS_FW_HOST_DIR}
    INSTALL_COMMAND ""
    BUILD_ALWAYS ON
    BUILD_BYPRODUCTS ${_host_products})
  set(_cvs_ws_tool ${CVS_FW_HOST_DIR}/cvs_fw_workspace_size)
  set(_cvs_ws_dep cvs_fw_host)
endif()
string(REPLACE ";" " " _cvs_profiles_text "${CVS_FW_PROFILES}")
add_custom_command(
  OUTPUT ${CVS_FW_WORKSPACE_HEADER}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CVS_FW_WORKSPACE_DIR}/cvs_fw
  COMMAND ${_cvs_ws_tool} ${CVS_FW_WORKSPACE_HEADER} ${CVS_FW_PROFILES}
  DEPENDS ${_cvs_ws_dep}
  COMMENT "Sizing the static workspaces of ${_cvs_profiles_text}"
  VERBATIM)
add_custom_target(cvs_fw_workspace_header DEPENDS ${CVS_FW_WORKSPACE_HEADER})

# ---- board support -------------------------------------------------------------------------
# An OBJECT library: its definitions (the trapping malloc above all) are always linked, ahead of
# any library member that would otherwise provide them.
if(CVS_EMBEDDED_PLATFORM STREQUAL "mps2-an500")
  add_library(cvs_fw_platform OBJECT platform/mps2_an500/startup.cpp platform/mps2_an500/platform.cpp
                                     platform/mps2_an500/no_heap.cpp)
  set(_ld ${CMAKE_CURRENT_SOURCE_DIR}/platform/mps2_an500/mps2_an500.ld)
  target_link_options(cvs_fw_platform INTERFACE -T${_ld} -Wl,--print-memory-usage)
  set_target_properties(cvs_fw_platform PROPERTIES INTERFACE_LINK_DEPENDS ${_ld})
elseif(CVS_EMBEDDED_PLATFORM STREQUAL "hosted")
  add_library(cvs_fw_platform OBJECT platform/hosted/platform.cpp)
else()
  message(FATAL_ERROR "CVS_EMBEDDED_PLATFORM must be mps2-an500 or hosted, got '${CVS_EMBEDDED_PLATFORM}'")
endif()
target_include_directories(cvs_fw_platform PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(cvs_fw_platform PRIVATE -ffp-contract=off -Wall -Wextra)

# ---- the self-test, one image per frame profile ------------------------------------------------
set(CVS_VECTORS_DIR ${CVS_REPO_DIR}/tests/data/embedded)
file(GLOB _cvs_vector_files CONFIGURE_DEPENDS ${CVS_VECTORS_DIR}/manifest.json ${CVS_VECTORS_DIR}/*.csv
     ${CVS_VECTORS_DIR}/*/*.ppm)
set(CVS_FW_SELFTESTS "")
foreach(p IN LISTS CVS_FW_PROFILES)
  set(_vdir ${CMAKE_CURRENT_BINARY_DIR}/vectors/${p})
  add_custom_command(
    OUTPUT ${_vdir}/cvs_fw/vectors.hpp ${_vdir}/vectors_data.cpp
    COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/tools/gen_vectors.py
            --manifest ${CVS_VECTORS_DIR}/manifest.json --profile ${p} --out-dir ${_vdir}
    DEPENDS ${_cvs_vector_files} ${CMAKE_CURRENT_SOURCE_DIR}/tools/gen_vectors.py
    COMMENT "Embedding the ${p} test vectors"
    VERBATIM)
  set(_t cvs_fw_selftest_${p})
  add_executable(${_t} src/selftest.cpp ${_vdir}/vectors_data.cpp)
  target_include_directories(${_t} PRIVATE ${_vdir} ${CVS_FW_WORKSPACE_DIR})
  target_link_libraries(${_t} PRIVATE cvs_fw_platform cvs::core)
  target_compile_options(${_t} PRIVATE -ffp-contract=off -Wall -Wextra)
  add_dependencies(${_t} cvs_defaults_header cvs_fw_workspace_header)
  if(CVS_EMBEDDED_PLATFORM STREQUAL "mps2-an500")
    target_link_options(${_t} PRIVATE -Wl,-Map=$<TARGET_FILE:${_t}>.map)
  endif()
  list(APPEND CVS_FW_SELFTESTS ${_t})
endforeach()

if(CVS_EMBEDDED_PLATFORM STREQUAL "mps2-an500")
  foreach(via new malloc)
    add_executable(cvs_fw_heap_trap_${via} src/heap_trap_check.cpp)
    target_link_libraries(cvs_fw_heap_trap_${via} PRIVATE cvs_fw_platform)
    target_compile_definitions(cvs_fw_heap_trap_${via} PRIVATE CVS_FW_TRAP_VIA_NEW=$<STREQUAL:${via},new>)
  endforeach()
endif()

if(CVS_FW_STANDALONE)
  return()
endif()

# ---- tests -------------------------------------------------------------------------------------
set(CVS_FW_RUNS_DIR ${CMAKE_CURRENT_BINARY_DIR}/runs)
foreach(p IN LISTS CVS_FW_PROFILES)
  add_test(NAME embedded.selftest.${p} COMMAND cvs_fw_selftest_${p})
  set_tests_properties(embedded.selftest.${p} PROPERTIES
    PASS_REGULAR_EXPRESSION "CVS-EMBEDDED-SELFTEST: PASS"
    FAIL_REGULAR_EXPRESSION "FATAL|SELFTEST: FAIL"
    TIMEOUT 600)
  if(CMAKE_CROSSCOMPILING)
    if(NOT CMAKE_CROSSCOMPILING_EMULATOR)
      message(WARNING "No CMAKE_CROSSCOMPILING_EMULATOR: the emulated comparison is not run")
      continue()
    endif()
    # the emulated target against the host build of the same program on the same vectors
    add_test(NAME embedded.compare.${p}
      COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tools/compare_runs.py
              --log-dir ${CVS_FW_RUNS_DIR} --name ${p}
              --reference ${CVS_FW_HOST_DIR}/cvs_fw_selftest_${p}
              --target ${CMAKE_CROSSCOMPILING_EMULATOR} $<TARGET_FILE:cvs_fw_selftest_${p}>)
    set_tests_properties(embedded.compare.${p} PROPERTIES TIMEOUT 900)
  endif()
endforeach()

if(CVS_EMBEDDED_PLATFORM STREQUAL "mps2-an500")
  foreach(via new malloc)
    add_test(NAME embedded.heap_trap.${via} COMMAND cvs_fw_heap_trap_${via})
    set_tests_properties(embedded.heap_trap.${via} PROPERTIES
      PASS_REGULAR_EXPRESSION "FATAL: heap allocation attempted"
      FAIL_REGULAR_EXPRESSION "NOT TRAPPED"
      TIMEOUT 60)
  endforeach()
endif()

# hosted builds (host, aarch64): the counting allocator around the per-frame and per-sample calls
if(CVS_EMBEDDED_PLATFORM STREQUAL "hosted" AND CVS_BUILD_TESTS)
  find_path(DOCTEST_INCLUDE_DIR doctest/doctest.h REQUIRED)
  list(GET CVS_FW_PROFILES -1 _p)
  set(_vdir ${CMAKE_CURRENT_BINARY_DIR}/vectors/${_p})
  add_executable(test_fw_no_heap tests/test_no_heap.cpp ${_vdir}/vectors_data.cpp)
  target_include_directories(test_fw_no_heap PRIVATE ${_vdir} ${CVS_FW_WORKSPACE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/include
                             ${DOCTEST_INCLUDE_DIR})
  target_link_libraries(test_fw_no_heap PRIVATE cvs::core)
  target_compile_options(test_fw_no_heap PRIVATE -ffp-contract=off)
  # calls from the statically linked core and the test itself go through the counting wrappers
  target_link_options(test_fw_no_heap PRIVATE -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc
                      -Wl,--wrap=aligned_alloc -Wl,--wrap=posix_memalign)
  add_dependencies(test_fw_no_heap cvs_defaults_header cvs_fw_workspace_header)
  add_test(NAME embedded.no_heap COMMAND test_fw_no_heap)
endif()
