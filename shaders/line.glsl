// The varyings of line passes (edges and the program's lines) between the
// vertex, geometry and fragment stages. Include after restyle.glsl.
#ifndef RESTYLE_LINE_GLSL
#define RESTYLE_LINE_GLSL

#if defined(RS_STAGE_VERTEX)
#define RS_LINE_OUT out
#define RS_LINE_ARRAY
#elif defined(RS_STAGE_GEOMETRY)
#define RS_LINE_ARRAY []
#endif

#if defined(RS_STAGE_VERTEX)
layout(location = 0) out vec3 rs_v_eye;
layout(location = 1) out vec4 rs_v_color;
layout(location = 2) flat out uint rs_v_edge;   // edge index, or 0xffffffff for the program's lines
layout(location = 3) flat out uint rs_v_batch;
layout(location = 4) flat out uint rs_v_instance;
#elif defined(RS_STAGE_GEOMETRY)
layout(location = 0) in vec3 rs_v_eye[];
layout(location = 1) in vec4 rs_v_color[];
layout(location = 2) flat in uint rs_v_edge[];
layout(location = 3) flat in uint rs_v_batch[];
layout(location = 4) flat in uint rs_v_instance[];
#endif

#if defined(RS_STAGE_GEOMETRY)
#define RS_LINE_VARYING out
#elif defined(RS_STAGE_FRAGMENT)
#define RS_LINE_VARYING in
#endif
#ifdef RS_LINE_VARYING
// What the fragment stage of a line pass gets (rs_line, rs_line_extend from restyle.glsl too).
layout(location = 0) RS_LINE_VARYING vec3 rs_eye;
layout(location = 1) RS_LINE_VARYING vec4 rs_color;
layout(location = 2) flat RS_LINE_VARYING uint rs_edge;
layout(location = 3) flat RS_LINE_VARYING uint rs_batch;
layout(location = 4) flat RS_LINE_VARYING uint rs_instance;
layout(location = 5) flat RS_LINE_VARYING uint rs_edge_flags;  // RS_EDGE_* (silhouette as decided for this view)
#endif
#ifdef RS_STAGE_FRAGMENT
layout(location = 14) noperspective in vec4 rs_line;
layout(location = 15) flat in vec2 rs_line_extend;
#endif

#endif
