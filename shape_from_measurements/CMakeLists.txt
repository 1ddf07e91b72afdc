find_package(Ceres REQUIRED)
pkg_check_modules(NLOPT_CXX REQUIRED IMPORTED_TARGET nlopt_cxx)

d3p_add_module(shape_from_measurements
    SOURCES batch_fit.cc measurement_catalogue.cc measurement_landmarks.cc measurements.cc measuring_band.cc pso.cc shape_fit.cc shape_function.cc shape_prior.cc tape_sheet.cc
    DEPS d3p::core d3p::body nlohmann_json::nlohmann_json PkgConfig::NLOPT_CXX Ceres::ceres Threads::Threads)
