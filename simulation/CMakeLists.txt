# The synthetic studio, bodies and a reference rasteriser: `d3p studio simulate`,
# the tests' independent truth and the benchmarks' baselines.
d3p_add_module(simulation SOURCES cpu_raster.cc studio.cc synthetic_body.cc
    DEPS d3p::core d3p::body d3p::groundtruth opencv_core)
