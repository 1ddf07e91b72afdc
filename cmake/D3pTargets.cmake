# Helpers shared by every module: one library per module folder, d3p::<module> alias.

set(D3P_WARNING_FLAGS -Wall -Wextra -Wpedantic)
# GCC 12 reports false -Wrestrict positives inside libstdc++'s string
# concatenation at -O3 (GCC bug 105329); the code is fine.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  list(APPEND D3P_WARNING_FLAGS -Wno-restrict)
endif()
if(D3P_WERROR)
  list(APPEND D3P_WARNING_FLAGS -Werror)
endif()

# d3p_add_module(NAME SOURCES ... DEPS ...)
function(d3p_add_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(d3p_${name} ${ARG_SOURCES})
  add_library(d3p::${name} ALIAS d3p_${name})
  target_include_directories(d3p_${name} PUBLIC
      $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
      $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>)
  target_compile_options(d3p_${name} PRIVATE ${D3P_WARNING_FLAGS})
  target_link_libraries(d3p_${name} PUBLIC ${ARG_DEPS})
  set_target_properties(d3p_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()
