set(D3P_BODY_SOURCES bvh.cc bvh_retarget.cc makehuman.cc makehuman_import.cc rest_pose.cc skeleton.cc skeleton_fit.cc skinning.cc)
list(TRANSFORM D3P_BODY_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
# The file readers alone (they need only core): what the fuzzers instrument.
set(D3P_BODY_READER_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/bvh.cc ${CMAKE_CURRENT_SOURCE_DIR}/makehuman.cc PARENT_SCOPE)

d3p_add_module(body SOURCES ${D3P_BODY_SOURCES} DEPS d3p::core)
