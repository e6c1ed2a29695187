#version 450
#extension GL_GOOGLE_include_directive : require
// A flat fill in the param colour `fill` (default white) that writes depth,
// so the line passes after it hide what it covers. Honours the program's
// culling. Its pass pushes the depth back by its own depth slope times a
// few pixels (the pass key depth_slope, a slope-scaled polygon offset as
// glPolygonOffset(factor, 0)): the built-in styles use half the widest line
// plus one pixel. So the whole width of a line passes where the surface
// under it turns away steeply (the inner half of a silhouette line over a
// curved surface, which a constant bias would hide) while lines behind
// other surfaces stay hidden.
// With the bool param show_hidden set it draws nothing (and so hides nothing).
#include "restyle.glsl"
#include "mesh.glsl"

layout(location = 0) out vec4 out_color;

void main() {
#ifdef show_hidden
  if (show_hidden) discard;
#endif
  if (rsProgramCulled(rs_batch)) discard;
#ifdef fill
  out_color = fill;
#else
  out_color = vec4(1.0);
#endif
}
