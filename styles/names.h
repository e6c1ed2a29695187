// Internal to styles/: the rules for the names of params and textures.
#pragma once

#include <string>

namespace restyle::styles {

// Why name cannot name a param or texture in GLSL ("is a GLSL keyword"),
// or "" when it can: it must be a GLSL identifier, not start with "rs" or
// "gl_" (the renderer's), not contain "__", and be neither a GLSL keyword
// or reserved word nor the name of a built-in function.
std::string glslNameProblem(const std::string& name);

}  // namespace restyle::styles
