#version 450
#extension GL_GOOGLE_include_directive : require
// Triangles with object-space positions, for textures fixed to the surface.
#define RS_OBJECT_SPACE 1
#include "restyle.glsl"
#include "mesh.glsl"
