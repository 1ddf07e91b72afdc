d3p_add_module(shape_from_measurements
    SOURCES measurements.cc shape_function.cc tape_sheet.cc
    DEPS d3p::core d3p::body nlohmann_json::nlohmann_json)
