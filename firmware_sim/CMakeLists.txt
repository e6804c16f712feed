# Hand firmware simulator: HLHC + six LLMCs + hand/object model, served over pty/stdio/TCP.
# Firmware style: fixed buffers, no heap after start-up, fixed-rate control loop.
add_library(cvs_fw STATIC
  src/protocol.cpp
  src/plant.cpp
  src/llmc.cpp
  src/hlhc.cpp)
target_include_directories(cvs_fw PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_options(cvs_fw PRIVATE -ffp-contract=off
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wconversion -Wno-sign-conversion>)

add_executable(cvs-firmware-sim src/main.cpp src/transport.cpp)
target_link_libraries(cvs-firmware-sim PRIVATE cvs_fw)
target_compile_options(cvs-firmware-sim PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)

if(DEFINED SKBUILD_PROJECT_NAME)
  install(TARGETS cvs-firmware-sim RUNTIME DESTINATION cvs_embedded/bin)
endif()

if(CVS_BUILD_TESTS)
  enable_testing()
  find_path(CVS_FW_DOCTEST_DIR doctest/doctest.h PATHS /usr/include REQUIRED)
  add_executable(test_firmware_sim
    tests/test_main.cpp
    tests/test_protocol.cpp
    tests/test_vectors.cpp
    tests/test_control.cpp
    tests/test_hlhc.cpp)
  target_include_directories(test_firmware_sim PRIVATE ${CVS_FW_DOCTEST_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  target_link_libraries(test_firmware_sim PRIVATE cvs_fw)
  target_compile_definitions(test_firmware_sim PRIVATE CVS_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
  add_test(NAME firmware_sim.unit COMMAND test_firmware_sim)
endif()

# libFuzzer target for the frame parser and dispatcher (clang only; see .ci/steps/40-hand.sh).
option(CVS_FW_FUZZ "Build the libFuzzer fuzzer of the firmware frame parser (clang)" OFF)
if(CVS_FW_FUZZ)
  add_executable(fuzz_frame_parser fuzz/fuzz_frame_parser.cpp)
  target_link_libraries(fuzz_frame_parser PRIVATE cvs_fw)
  target_compile_options(fuzz_frame_parser PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_frame_parser PRIVATE -fsanitize=fuzzer,address,undefined)
  target_compile_options(cvs_fw PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
endif()
