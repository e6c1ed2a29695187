#version 450
#extension GL_GOOGLE_include_directive : require
// Depth-cued wireframe (Mohr & Gleicher 2001 §4.1.1), vertex stage of the
// edge pass: each end's depth cue t in [0, 1] (0 at the nearest visible
// geometry, 1 at the farthest), handed on in rs_v_color.x (the line's
// colour is the style's, not the program's).
//
// The near and far of the visible geometry are estimated per frame, the
// same way by every vertex: the eye-space depths of up to depth_samples
// vertices spread evenly over the frame's vertex buffer, those inside their
// batch's view volume. Fewer on big frames (about a million samples per
// frame in all, at least 16 per vertex), so the estimate costs little. Params near_fade / far_fade then move the ends of the
// ramp inside that range (0 and 1: the whole range).
#include "restyle.glsl"
#include "line.glsl"

#ifndef depth_samples
#define depth_samples 96
#endif
#ifndef near_fade
#define near_fade 0.0
#endif
#ifndef far_fade
#define far_fade 1.0
#endif

// The depth this cue measures: distance along the view axis.
float cueDepth(vec3 eye) { return -eye.z; }

void main() {
  uint e = rsEdgeOfVertex();
  RsVertex v = rsVertex(rsEdgeEndVertex(e));
  uint bi = v.info.x;

  uint count = uint(rs_vertices.length());
  uint budget = uint(1.0e6 / float(max(2u * uint(rs_edges.length()), 1u)));
  uint samples = min(count, clamp(budget, min(16u, uint(depth_samples)), uint(depth_samples)));
  float zmin = 1e30, zmax = -1e30;
  for (uint i = 0u; i < samples; ++i) {
    uint k = min(count - 1u, uint((float(i) + 0.5) * float(count) / float(samples)));
    RsVertex s = rsVertex(k);
    vec4 c = rs_batches[s.info.x].projection * vec4(s.position.xyz, 1.0);
    if (any(greaterThan(abs(c.xyz), vec3(c.w))) || c.w <= 0.0) continue;
    float d = cueDepth(s.position.xyz);
    zmin = min(zmin, d);
    zmax = max(zmax, d);
  }
  float d = cueDepth(v.position.xyz);
  float t = 0.0;
  if (zmax > zmin) {
    float lo = mix(zmin, zmax, near_fade), hi = mix(zmin, zmax, far_fade);
    t = clamp((d - lo) / max(hi - lo, 1e-6 * abs(hi) + 1e-20), 0.0, 1.0);
  }

  // A small pull toward the eye, as ink_edge.vert, for the optional hiding pass.
  vec3 p = v.position.xyz;
  if (rsOrthographic(bi)) p.z += 0.002 * max(abs(p.z), 1.0);
  else p *= 0.998;
  rs_v_edge = e;
  rs_v_eye = v.position.xyz;
  rs_v_color = vec4(t, 0.0, 0.0, 1.0);
  rs_v_batch = bi;
  rs_v_instance = uint(gl_InstanceIndex);
  gl_Position = rsPosition(p, bi);
}
