# libFuzzer targets, one per reader; each runs for a bounded time as a ctest
# test (label "fuzz"). Needs clang: scripts/test builds the test tree with it.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(WARNING "D3P_BUILD_FUZZERS needs clang (CXX=clang++); fuzzers are not built")
  return()
endif()

set(D3P_FUZZ_SECONDS 15 CACHE STRING "Seconds each fuzzer runs in the test suite")
set(D3P_FUZZ_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)

# The core library, the body readers and the joints3d.jsonl reader instrumented for coverage and sanitizers.
add_library(d3p_core_fuzz STATIC ${D3P_CORE_SOURCES} ${D3P_BODY_READER_SOURCES} ${D3P_GROUNDTRUTH_READER_SOURCES})
target_include_directories(d3p_core_fuzz PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(d3p_core_fuzz PUBLIC ${D3P_CORE_DEPS} opencv_imgproc)
target_compile_options(d3p_core_fuzz PUBLIC ${D3P_FUZZ_FLAGS} -fsanitize=fuzzer-no-link)
target_link_options(d3p_core_fuzz PUBLIC -fsanitize=address,undefined)

set(D3P_FUZZERS cameras_json mrcal colmap opencv_storage pose2sim openpose coco session bvh obj body_model joints3d)
foreach(name IN LISTS D3P_FUZZERS)
  add_executable(fuzz_${name} fuzz_${name}.cc)
  target_link_libraries(fuzz_${name} PRIVATE d3p_core_fuzz)
  target_compile_options(fuzz_${name} PRIVATE ${D3P_WARNING_FLAGS})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  add_test(NAME fuzz.${name}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer $<TARGET_FILE:fuzz_${name}>
                   ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name} ${D3P_FUZZ_SECONDS})
  set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT 600)
endforeach()
