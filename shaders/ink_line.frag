#version 450
#extension GL_GOOGLE_include_directive : require
// Anti-aliased lines in the param colour `ink` (default black); creases, the
// program's own lines and every other edge that is not a silhouette or a
// boundary in `crease_ink` when the style declares it. With the bool param
// show_creases false, creases (that are not also silhouettes or boundaries)
// are not drawn.
#include "restyle.glsl"
#include "line.glsl"

layout(location = 0) out vec4 out_color;

void main() {
#ifdef show_creases
  if (!show_creases && (rs_edge_flags & (RS_EDGE_SILHOUETTE | RS_EDGE_BOUNDARY | RS_EDGE_DRAWN)) == 0u &&
      (rs_edge_flags & RS_EDGE_CREASE) != 0u)
    discard;
#endif
  float cover = rsLineAlpha(rs_line, rs_line_extend);
  if (cover <= 0.0) discard;
#ifdef ink
  vec4 c = ink;
#else
  vec4 c = vec4(0.0, 0.0, 0.0, 1.0);
#endif
#ifdef crease_ink
  if ((rs_edge_flags & (RS_EDGE_SILHOUETTE | RS_EDGE_BOUNDARY)) == 0u) c = crease_ink;
#endif
  out_color = vec4(c.rgb, c.a * cover);
}
