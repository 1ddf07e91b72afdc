pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)

d3p_add_module(iuv_render
    SOURCES offscreen_context.cc shaded_renderer.cc
    DEPS d3p::core PkgConfig::OSMESA opencv_imgproc)
