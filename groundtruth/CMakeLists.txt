d3p_add_module(groundtruth
    SOURCES triangulation.cc cross_validation.cc joints3d.cc joints3d_io.cc person_association.cc
    DEPS d3p::core opencv_imgproc)
