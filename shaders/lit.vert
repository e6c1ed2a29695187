#version 450
#extension GL_GOOGLE_include_directive : require
// Triangles and points with the program's fixed-function lighting per vertex.
#define RS_FIXED_FUNCTION 1
#include "restyle.glsl"
#include "mesh.glsl"
