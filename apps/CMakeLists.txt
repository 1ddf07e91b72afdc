add_library(d3p_cli STATIC cli.cc command_body.cc command_body_model.cc command_cameras.cc command_pose.cc command_render.cc command_segment.cc command_session.cc command_shape.cc command_studio.cc command_triangulate.cc command_version.cc)
target_link_libraries(d3p_cli PUBLIC d3p::core d3p::body d3p::groundtruth d3p::shape_from_measurements d3p::model_build d3p::iuv_render d3p::simulation d3p::solver d3p::segmentation CLI11::CLI11 yaml-cpp opencv_imgcodecs)
target_compile_options(d3p_cli PRIVATE ${D3P_WARNING_FLAGS})
# The committed pose prior (data/pose_prior.json, made by d3p pose learn-prior) beside the binary.
if(EXISTS ${PROJECT_SOURCE_DIR}/data/pose_prior.json)
  configure_file(${PROJECT_SOURCE_DIR}/data/pose_prior.json ${PROJECT_BINARY_DIR}/share/d3p/pose_prior.json COPYONLY)
endif()
# The committed shape prior (data/shape_prior.json, made by d3p shape learn-prior) beside the binary.
if(EXISTS ${PROJECT_SOURCE_DIR}/data/shape_prior.json)
  configure_file(${PROJECT_SOURCE_DIR}/data/shape_prior.json ${PROJECT_BINARY_DIR}/share/d3p/shape_prior.json COPYONLY)
endif()

add_executable(d3p main.cc)
target_link_libraries(d3p PRIVATE d3p_cli)
target_compile_options(d3p PRIVATE ${D3P_WARNING_FLAGS})
set_target_properties(d3p PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# The default body model beside the binary (bin/../share/d3p/), built by
# `d3p body build-default` from the shared data when it is there; without it,
# body commands given no --model stop with an error that says how to build
# one (LoadDefaultBodyModel in body/model_location.h).
if(EXISTS "${D3P_DATA_DIR}/makehuman/3dobjs/base.obj" AND EXISTS "${D3P_DATA_DIR}/ansur2")
  set(D3P_DEFAULT_MODEL ${PROJECT_BINARY_DIR}/share/d3p/default_body.d3pbody)
  add_custom_command(OUTPUT ${D3P_DEFAULT_MODEL}
      COMMAND d3p body build-default --quiet --data ${D3P_DATA_DIR} -o ${D3P_DEFAULT_MODEL}
      DEPENDS d3p
      COMMENT "Building the default body model")
  add_custom_target(default_body_model ALL DEPENDS ${D3P_DEFAULT_MODEL})
else()
  message(STATUS "d3p: no shared data at ${D3P_DATA_DIR}; the default body model is not built")
endif()
