# Google Benchmark programs; bench/run runs them all and writes a markdown report.
function(d3p_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE benchmark::benchmark ${ARG_DEPS})
  target_compile_options(${name} PRIVATE ${D3P_WARNING_FLAGS})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
endfunction()

d3p_add_benchmark(bench_projection SOURCES bench_projection.cc DEPS d3p::core opencv_calib3d)
d3p_add_benchmark(bench_body SOURCES bench_body.cc DEPS d3p::body d3p::simulation)
d3p_add_benchmark(bench_labels SOURCES bench_labels.cc DEPS d3p::iuv_render d3p::body d3p::simulation)
d3p_add_benchmark(bench_measurements SOURCES bench_measurements.cc DEPS d3p::shape_from_measurements d3p::model_build d3p::body)
d3p_add_benchmark(bench_triangulation SOURCES bench_triangulation.cc DEPS d3p::groundtruth d3p::simulation)
