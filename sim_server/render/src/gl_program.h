#pragma once
// Compiling and linking a GLSL program, for the shaded and the shadow-map passes.
#include "gl_headers.h"

namespace reach::render {

// Throws std::runtime_error with the GLSL log if compiling or linking fails.
GLuint buildProgram(const char* vertex_source, const char* fragment_source);

}  // namespace reach::render
