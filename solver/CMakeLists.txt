d3p_add_module(solver
    SOURCES chart_lookup.cc mask_field.cc normal_equations.cc pose_energy.cc pose_prior.cc pose_solver.cc
    DEPS d3p::core d3p::body opencv_imgproc nlohmann_json::nlohmann_json)
