// Helpers shared by the drawn-by-hand styles (colored-pencil,
// colored-pencil-2001, pencil, hatching, blueprint). Include after
// restyle.glsl (and mesh.glsl or line.glsl).
//
//   graphiteBaseColor   the object's own colour (material or vertex colour)
//   graphitePixel       the fragment's pixel, y up as in GL (fragment stage)
//   graphiteGrain       paper grain of a "paper" texture in [-1, 1]
//   graphiteTooth       its fine part only (what breaks a stroke)
//   graphiteHatch       screen-space pencil strokes along a direction
#ifndef GRAPHITE_COMMON_GLSL
#define GRAPHITE_COMMON_GLSL

// The colour the program gave the object: the front material's diffuse
// when it lights without colour material on the diffuse term, else the
// vertex colour.
vec4 graphiteBaseColor(uint b, vec4 vertex_color) {
  uint s = rs_batches[b].info.x;
  if ((rs_states[s].flags.x & RS_ENABLE_LIGHTING) == 0u) return vertex_color;
  uint cm = rs_states[s].color_material.x;
  if ((cm & RS_CM_FRONT) != 0u && (cm & RS_CM_DIFFUSE) != 0u) return vertex_color;
  return rs_states[s].material[0].diffuse;
}

float graphiteLuma(vec3 c) { return dot(c, vec3(0.299, 0.587, 0.114)); }

#ifdef RS_STAGE_FRAGMENT
// The fragment's position in target pixels, x right and y up (the target
// is drawn with a flipped viewport, so gl_FragCoord.y runs down).
vec2 graphitePixel() { return vec2(gl_FragCoord.x, rs.target.y - gl_FragCoord.y); }
#endif

// Paper grain at pixel px, one texel per pixel, tiled: the "paper" texture
// is 0.9 +- 0.1 * strength, returned as -strength..strength.
float graphiteGrain(sampler2D paper_tex, vec2 px) {
  float g = textureLod(paper_tex, px / vec2(textureSize(paper_tex, 0)), 0.0).r;
  return clamp((g - 0.9) * 10.0, -1.0, 1.0);
}

// Only the fine tooth of the paper (the grain less its blur over a few
// pixels), about -strength..strength: what breaks a pencil stroke.
float graphiteTooth(sampler2D paper_tex, vec2 px) {
  vec2 inv = 1.0 / vec2(textureSize(paper_tex, 0));
  vec2 uv = px * inv;
  float g = textureLod(paper_tex, uv, 0.0).r;
  float blur = 0.25 * (textureLod(paper_tex, uv + vec2(5.0, 1.0) * inv, 0.0).r +
                       textureLod(paper_tex, uv - vec2(5.0, 1.0) * inv, 0.0).r +
                       textureLod(paper_tex, uv + vec2(-1.0, 5.0) * inv, 0.0).r +
                       textureLod(paper_tex, uv - vec2(-1.0, 5.0) * inv, 0.0).r);
  return clamp((g - blur) * 25.0, -1.0, 1.0);
}

// One layer of strokes at angle bin `bin` (angle = bin * PI / bins): rows
// `spacing` pixels apart, each row cut into strokes of about `len` pixels
// with random phase; a stroke is drawn when its random rank is under
// `density`, slightly offset and wobbling, tapered at both ends. Returns
// ink coverage 0..1 at pixel px.
float graphiteHatchLayer(vec2 px, int bin, int bins, float spacing, float width, float len, float density,
                         uint seed) {
  float ang = float(bin) * RS_PI / float(bins);
  vec2 dir = vec2(cos(ang), sin(ang));
  vec2 nrm = vec2(-dir.y, dir.x);
  float u = dot(px, nrm) / spacing;
  float v = dot(px, dir);
  float row = floor(u);
  uint rs_row = rsHash(uint(int(row) + 65536) * 0x9e3779b9u ^ (uint(bin) * 0x85ebca6bu) ^ seed);
  float phase = rsHash01(rs_row) * len;
  float sv = (v + phase) / len;
  float seg = floor(sv);
  uint h = rsHash(rs_row ^ uint(int(seg) + 65536) * 0xc2b2ae35u);
  float rank = rsHash01(h);
  if (rank >= density) return 0.0;
  float a = fract(sv);
  // Each stroke: its own offset across the row, a slow wobble, a taper.
  float centre = 0.5 + (rsHash01(h + 1u) - 0.5) * 0.35 + 0.06 * sin(v * 0.045 + rsHash01(h + 2u) * 6.2832);
  float taper = smoothstep(0.0, 0.12, a) * smoothstep(1.0, 0.82, a);
  float dist = abs(fract(u) - centre) * spacing;
  float half_w = 0.5 * width * (0.55 + 0.45 * taper);
  float press = 0.75 + 0.25 * rsHash01(h + 3u);
  return clamp(half_w + 0.5 - dist, 0.0, 1.0) * press * (0.35 + 0.65 * taper);
}

// Strokes along screen direction dir (any length; y up), for a surface of
// the given darkness 0..1: more, wider strokes where darker. The direction
// is snapped to `bins` angles over 180 degrees and the two nearest are
// cross-faded over a narrow band, so stroke rows stay straight (no
// spiralling around the screen origin) while the direction follows the
// surface. Returns ink coverage 0..1.
float graphiteHatch(vec2 px, vec2 dir, float darkness, float spacing, float width, float len, uint seed) {
  const int bins = 12;
  float ang = atan(dir.y, dir.x);
  if (ang < 0.0) ang += RS_PI;
  float t = ang / (RS_PI / float(bins));
  int b0 = int(floor(t));
  float f = smoothstep(0.3, 0.7, fract(t));
  int b1 = b0 + 1;
  b0 = b0 % bins;
  b1 = b1 % bins;
  float density = clamp(darkness * 1.25, 0.0, 1.0);
  float w = width * mix(0.6, 1.25, darkness);
  float c = 0.0;
  if (f < 1.0) c += (1.0 - f) * graphiteHatchLayer(px, b0, bins, spacing, w, len, density, seed);
  if (f > 0.0) c += f * graphiteHatchLayer(px, b1, bins, spacing, w, len, density, seed);
  return c;
}

#endif
