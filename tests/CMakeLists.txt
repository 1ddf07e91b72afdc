include(GoogleTest)

add_library(d3p_test_support STATIC test_support.cc)
target_link_libraries(d3p_test_support PUBLIC d3p::core GTest::gtest)
target_compile_definitions(d3p_test_support PUBLIC
    D3P_DEFAULT_DATA_DIR="${D3P_DATA_DIR}"
    D3P_BINARY="$<TARGET_FILE:d3p>"
    D3P_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_options(d3p_test_support PRIVATE ${D3P_WARNING_FLAGS})

# The default body model for tests: the one the build made beside the binary
# (absent without the shared data; the tests that need it then skip).
add_library(d3p_test_body STATIC default_model_for_tests.cc)
target_link_libraries(d3p_test_body PUBLIC d3p_test_support d3p::body)
target_compile_definitions(d3p_test_body PRIVATE D3P_BUILT_DEFAULT_MODEL="${PROJECT_BINARY_DIR}/share/d3p/default_body.d3pbody")
target_compile_options(d3p_test_body PRIVATE ${D3P_WARNING_FLAGS})

# d3p_add_test(NAME SOURCES ... DEPS ...): one gtest binary, each TEST a ctest test.
function(d3p_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE d3p_test_support GTest::gtest_main GTest::gmock ${ARG_DEPS})
  target_compile_options(${name} PRIVATE ${D3P_WARNING_FLAGS})
  # Tests that skip (e.g. without the shared data) show as skipped in ctest, not passed.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 300 SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
endfunction()

d3p_add_test(core_tests
    SOURCES core/rigid3_test.cc core/camera_test.cc core/camera_formats_test.cc
            core/bad_input_test.cc core/keypoints_test.cc core/session_test.cc core/file_io_test.cc
            core/logging_test.cc core/npy_test.cc core/error_test.cc core/python_literal_test.cc core/json_fields_test.cc
            core/enum_names_test.cc core/output_folder_test.cc
    DEPS opencv_calib3d)
d3p_add_test(body_tests SOURCES body/bvh_test.cc body/skeleton_test.cc body/skinning_test.cc body/makehuman_test.cc body/skeleton_fit_test.cc body/bvh_retarget_test.cc body/body_model_test.cc body/surface_quality_test.cc DEPS d3p::body d3p::model_build d3p::simulation d3p_test_body)
# The body tests read the default model built beside the binary, so the
# build makes it first (model_build_tests checks that a fresh build gives
# the same bytes).
if(TARGET default_body_model)
  add_dependencies(body_tests default_body_model)
endif()
d3p_add_test(iuv_render_tests SOURCES iuv_render/shaded_renderer_test.cc iuv_render/label_renderer_test.cc iuv_render/label_writer_test.cc
             DEPS d3p::iuv_render d3p::body d3p::model_build d3p::simulation d3p_test_body opencv_imgcodecs opencv_calib3d)
if(TARGET default_body_model)
  add_dependencies(iuv_render_tests default_body_model)
endif()
d3p_add_test(shape_from_measurements_tests SOURCES shape_from_measurements/measurements_test.cc shape_from_measurements/tape_sheet_test.cc shape_from_measurements/shape_fit_test.cc shape_from_measurements/batch_fit_test.cc
             DEPS d3p::shape_from_measurements d3p::model_build d3p::body d3p_test_body)
if(TARGET default_body_model)
  add_dependencies(shape_from_measurements_tests default_body_model)
endif()
d3p_add_test(model_build_tests
    SOURCES model_build/default_model_test.cc model_build/makehuman_import_test.cc model_build/rest_pose_test.cc model_build/shape_space_test.cc model_build/template_body_test.cc
    DEPS d3p::model_build d3p::body d3p::shape_from_measurements d3p_test_body)
if(TARGET default_body_model)
  add_dependencies(model_build_tests default_body_model)
endif()
d3p_add_test(cli_tests SOURCES apps/cli_test.cc apps/command_test.cc apps/resume_test.cc apps/probe_test.cc apps/pose_command_test.cc segmentation/green_composite.cc DEPS d3p_cli opencv_imgcodecs)
add_dependencies(cli_tests d3p)

if(D3P_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
# The solver's synthetic studio frame (tests/solver/solver_scene.h), shared by the solver and ground-truth tests.
add_library(d3p_test_solver_scene STATIC solver/solver_scene.cc)
target_link_libraries(d3p_test_solver_scene PUBLIC d3p::solver d3p::iuv_render d3p::shape_from_measurements d3p::simulation d3p::body d3p_test_body)
target_compile_options(d3p_test_solver_scene PRIVATE ${D3P_WARNING_FLAGS})

d3p_add_test(groundtruth_tests
    SOURCES groundtruth/pose_sequence_test.cc groundtruth/triangulation_test.cc groundtruth/cross_validation_test.cc groundtruth/joints3d_test.cc groundtruth/joints3d_io_test.cc groundtruth/person_association_test.cc groundtruth/point_tracks_test.cc groundtruth/people_test.cc groundtruth/real_stereo_test.cc
    DEPS d3p::groundtruth d3p::simulation d3p_test_body d3p_test_solver_scene opencv_imgcodecs opencv_calib3d)
if(TARGET default_body_model)
  add_dependencies(groundtruth_tests default_body_model)
endif()

# The module table of docs/design.md against the CMake targets, and no shipped
# code including or linking anything under tests/.
add_test(NAME Layout.DesignTableMatchesCMakeAndNoShippedCodeUsesTests
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/layout/check_layout.py ${PROJECT_SOURCE_DIR})
d3p_add_test(segmentation_tests SOURCES segmentation/green_screen_test.cc segmentation/green_composite.cc
             DEPS d3p::segmentation opencv_imgcodecs)
d3p_add_test(solver_tests
    SOURCES solver/normal_equations_test.cc solver/pose_energy_test.cc solver/pose_solver_test.cc
    DEPS d3p::solver d3p_test_solver_scene)
if(TARGET default_body_model)
  add_dependencies(solver_tests default_body_model)
endif()
