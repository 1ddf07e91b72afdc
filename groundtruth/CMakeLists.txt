set(D3P_GROUNDTRUTH_SOURCES triangulation.cc cross_validation.cc joints3d.cc joints3d_io.cc person_association.cc point_tracks.cc sequence_triangulator.cc)
set(D3P_GROUNDTRUTH_POSE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/pose_sequence.cc)
set(D3P_GROUNDTRUTH_PLOT_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/triangulation_plot.cc)
list(TRANSFORM D3P_GROUNDTRUTH_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
# The joints3d.jsonl reader and what it needs, for its fuzzer.
set(D3P_GROUNDTRUTH_READER_SOURCES ${D3P_GROUNDTRUTH_SOURCES} PARENT_SCOPE)
d3p_add_module(groundtruth SOURCES ${D3P_GROUNDTRUTH_SOURCES} ${D3P_GROUNDTRUTH_PLOT_SOURCES} ${D3P_GROUNDTRUTH_POSE_SOURCES}
    DEPS d3p::core d3p::body d3p::solver d3p::iuv_render opencv_imgproc)
