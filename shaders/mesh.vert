#version 450
#extension GL_GOOGLE_include_directive : require
// Triangles and points: eye position, normal, colour per vertex.
#include "restyle.glsl"
#include "mesh.glsl"
