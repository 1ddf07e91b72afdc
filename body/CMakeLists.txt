set(D3P_BODY_SOURCES body_evaluator.cc body_files.cc body_model.cc body_model_file.cc bvh.cc bvh_retarget.cc chart_assignment.cc chart_flattening.cc displacement_smoothing.cc makehuman.cc
    mesh_export.cc mesh_topology.cc model_location.cc section_geometry.cc skeleton.cc surface_quality.cc skeleton_fit.cc skinning.cc)
list(TRANSFORM D3P_BODY_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
# The file readers alone (they need only core): what the fuzzers instrument.
set(D3P_BODY_READER_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/bvh.cc ${CMAKE_CURRENT_SOURCE_DIR}/makehuman.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/body_model.cc ${CMAKE_CURRENT_SOURCE_DIR}/body_model_file.cc ${CMAKE_CURRENT_SOURCE_DIR}/skeleton.cc ${CMAKE_CURRENT_SOURCE_DIR}/skinning.cc
    PARENT_SCOPE)

find_package(OpenMesh REQUIRED)
d3p_add_module(body SOURCES ${D3P_BODY_SOURCES} DEPS d3p::core OpenMeshCore nlohmann_json::nlohmann_json)
# Where ConfiguredDataDir() finds the shared data when $D3P_DATA_DIR is unset.
target_compile_definitions(d3p_body PRIVATE D3P_CONFIGURED_DATA_DIR="${D3P_DATA_DIR}")
