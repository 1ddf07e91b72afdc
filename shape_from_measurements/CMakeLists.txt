d3p_add_module(shape_from_measurements
    SOURCES measurements.cc
    DEPS d3p::core d3p::body)
