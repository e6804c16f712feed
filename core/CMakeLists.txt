# The C++ core: pure computation, no I/O, no clocks, no heap in the per-frame/per-sample path.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

file(GLOB CVS_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(cvs_core STATIC ${CVS_CORE_SOURCES})
add_library(cvs::core ALIAS cvs_core)
target_include_directories(cvs_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>)
target_link_libraries(cvs_core PUBLIC Eigen3::Eigen)
# Bit-identical floats across x86-64, Cortex-M7 and aarch64: no fused multiply-adds.
target_compile_options(cvs_core PRIVATE -ffp-contract=off
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wno-unused-parameter>)
target_compile_definitions(cvs_core PUBLIC EIGEN_MPL2_ONLY EIGEN_DONT_PARALLELIZE)

if(CVS_WITH_OPENCV)
  find_package(OpenCV REQUIRED COMPONENTS core imgproc)
  file(GLOB CVS_OPENCV_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/opencv/*.cpp)
  target_sources(cvs_core PRIVATE ${CVS_OPENCV_SOURCES})
  target_include_directories(cvs_core SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(cvs_core PUBLIC ${OpenCV_LIBS})
  target_compile_definitions(cvs_core PUBLIC CVS_HAVE_OPENCV=1)
endif()

if(CVS_BUILD_TESTS)
  add_subdirectory(tests)
endif()

if(NOT CMAKE_CROSSCOMPILING)
  add_executable(cvs_frame_bench tools/frame_bench.cpp)
  target_link_libraries(cvs_frame_bench PRIVATE cvs::core)
endif()
