#pragma once

// Compiling and linking a vertex + fragment shader program in the current
// OpenGL context; errors (with the driver's log) name `what`.

#include <string_view>

namespace d3p {

unsigned LinkShaderProgram(const char* vertex_source, const char* fragment_source,
                           std::string_view what);

}  // namespace d3p
