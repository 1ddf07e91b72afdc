add_library(d3p_cli STATIC cli.cc command_body.cc command_body_model.cc command_cameras.cc command_session.cc command_version.cc)
target_link_libraries(d3p_cli PUBLIC d3p::core d3p::body d3p::iuv_render CLI11::CLI11 yaml-cpp opencv_imgcodecs)
target_compile_options(d3p_cli PRIVATE ${D3P_WARNING_FLAGS})
target_compile_definitions(d3p_cli PRIVATE D3P_CONFIGURED_DATA_DIR="${D3P_DATA_DIR}")

add_executable(d3p main.cc)
target_link_libraries(d3p PRIVATE d3p_cli)
target_compile_options(d3p PRIVATE ${D3P_WARNING_FLAGS})
set_target_properties(d3p PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
