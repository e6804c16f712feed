# Cross builds: header-only dependencies come from the build machine.
#
# Eigen and doctest are header-only and architecture independent, so the build machine's Debian
# packages (libeigen3-dev, doctest-dev) serve every target. The toolchain files confine package
# and header searches to the target's root (CMAKE_FIND_ROOT_PATH), which has neither, so look
# them up outside it here. doctest lives directly in /usr/include, which must not be put on a
# cross compiler's include path (the build machine's libc headers would shadow the target's),
# so its header is copied into the build tree and that directory is used instead.
if(NOT CMAKE_CROSSCOMPILING)
  return()
endif()

find_package(Eigen3 3.3 QUIET NO_MODULE)  # a target sysroot with its own Eigen wins
if(NOT Eigen3_FOUND)
  find_package(Eigen3 3.3 REQUIRED NO_MODULE NO_CMAKE_FIND_ROOT_PATH)
endif()

if(CVS_BUILD_TESTS AND NOT DOCTEST_INCLUDE_DIR)
  find_file(CVS_HOST_DOCTEST_HEADER doctest/doctest.h NO_CMAKE_FIND_ROOT_PATH REQUIRED)
  set(_cvs_cross_inc ${CMAKE_BINARY_DIR}/cross-host-include)
  file(COPY ${CVS_HOST_DOCTEST_HEADER} DESTINATION ${_cvs_cross_inc}/doctest)
  set(DOCTEST_INCLUDE_DIR ${_cvs_cross_inc} CACHE PATH "doctest headers (copied from the build machine)" FORCE)
endif()
