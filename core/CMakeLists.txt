set(D3P_CORE_SOURCES
    ansur.cc
    camera.cc
    content_hash.cc
    camera_formats.cc
    camera_format_colmap.cc
    camera_format_d3p.cc
    camera_format_mrcal.cc
    camera_format_opencv.cc
    memory_tuning.cc
    npy.cc
    text_lines.cc
    camera_format_pose2sim.cc
    error.cc
    file_io.cc
    folder_lock.cc
    image_files.cc
    json_fields.cc
    keypoints.cc
    logging.cc
    opencv_storage_tree.cc
    output_folder.cc
    progress.cc
    python_literal.cc
    rigid3.cc
    session.cc)
list(TRANSFORM D3P_CORE_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
set(D3P_CORE_SOURCES ${D3P_CORE_SOURCES} PARENT_SCOPE)
set(D3P_CORE_DEPS Eigen3::Eigen nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs PkgConfig::TOMLPLUSPLUS PkgConfig::XXHASH
    yaml-cpp tinyxml2::tinyxml2)
set(D3P_CORE_DEPS ${D3P_CORE_DEPS} PARENT_SCOPE)

d3p_add_module(core SOURCES ${D3P_CORE_SOURCES} DEPS ${D3P_CORE_DEPS})
