d3p_add_module(groundtruth
    SOURCES triangulation.cc cross_validation.cc joints3d.cc person_association.cc
    DEPS d3p::core)
