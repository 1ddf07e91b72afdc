# Builds the default body model from the shared data (MakeHuman + ANSUR II):
# above body/ (the model it makes) and shape_from_measurements/ (the fit to
# the 44 means it bakes in).
d3p_add_module(model_build
    SOURCES default_model.cc landmark_rules.cc makehuman_import.cc population_centre.cc proportioning.cc
            rest_pose.cc shape_space.cc template_body.cc
    DEPS d3p::core d3p::body d3p::shape_from_measurements nlohmann_json::nlohmann_json)
