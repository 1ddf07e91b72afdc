d3p_add_module(segmentation
    SOURCES green_screen.cc segmentation_report.cc
    DEPS d3p::core opencv_imgproc)
