# Synthetic data and reference implementations shared by tests and benchmarks (no gtest inside).
add_library(d3p_synthetic STATIC synthetic_body.cc cpu_raster.cc studio.cc)
target_link_libraries(d3p_synthetic PUBLIC d3p::body d3p::groundtruth opencv_core)
target_compile_options(d3p_synthetic PRIVATE ${D3P_WARNING_FLAGS})
