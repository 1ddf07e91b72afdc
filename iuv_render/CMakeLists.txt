pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)

d3p_add_module(iuv_render
    SOURCES body_preview.cc cpu_label_raster.cc gl_program.cc label_fields.cc label_renderer.cc label_set.cc label_writer.cc offscreen_context.cc shaded_renderer.cc
    DEPS d3p::core d3p::body PkgConfig::OSMESA opencv_imgproc opencv_imgcodecs Threads::Threads)
