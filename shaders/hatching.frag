#version 450
#extension GL_GOOGLE_include_directive : require
// hatching (Praun, Hoppe, Webb, Finkelstein, "Real-Time Hatching", SIGGRAPH
// 2001): a tonal art map (`tam`, lightest tone first, mipmapped with strokes
// of one texel width at every level) fixed to the surface by a triplanar
// mapping of the object-space position, so strokes stick to the object and
// hold their density on screen at any scale; per pixel the lighting n.l
// picks two adjacent tones and blends them (Praun's six-way blend reduced
// to the two nearest).
#define RS_OBJECT_SPACE 1
#include "restyle.glsl"
#include "mesh.glsl"
#include "graphite_common.glsl"

layout(location = 0) out vec4 out_color;

float tamTone(vec3 p, vec3 w, float layer) {
  return w.x * texture(tam, vec3(p.yz, layer)).r + w.y * texture(tam, vec3(p.zx, layer)).r +
         w.z * texture(tam, vec3(p.xy, layer)).r;
}

void main() {
  if (rsProgramCulled(rs_batch)) discard;
  vec3 n = normalize(rs_normal);
  if (dot(n, rsViewDir(rs_eye, rs_batch)) < 0.0) n = -n;  // the side we see
  float lit = clamp(mix(fill_light, 1.0, max(dot(n, rs.light.xyz), 0.0)) * exposure, 0.0, 1.0);

  // Object-space normal (transpose of the modelview's rotation part) weights
  // the three planar projections.
  vec3 no = normalize(n * mat3(rs_batches[rs_batch].modelview));
  vec3 w = pow(abs(no), vec3(4.0));
  w /= w.x + w.y + w.z;
  vec3 p = rs_object_position * tam_scale;

  float tones = float(textureSize(tam, 0).z);
  float t = (1.0 - lit) * (tones - 1.0);
  float t0 = min(floor(t), tones - 2.0);
  float f = t - t0;
  float v = mix(tamTone(p, w, t0), tamTone(p, w, t0 + 1.0), f);
  // Above the lightest tone, fade to bare paper so highlights stay white.
  float lightest = clamp((1.0 - lit) * (tones - 1.0) * 2.0, 0.0, 1.0);
  v = mix(1.0, v, lightest);
  vec3 paper_tint = mix(vec3(1.0), graphiteBaseColor(rs_batch, rs_color).rgb, tint);
  out_color = vec4(mix(ink.rgb, paper_tint, v), 1.0);
}
