// The shader side of restyle: every style's shaders #include this file.
//
// It declares the Frame's buffers (set 0, layout in frame_layout.h), the
// style's params (each param is a #define naming its slot, generated into
// the preamble together with RS_TEXTURES, the style's samplers in set 1),
// the pass's push constants, and the helpers the built-in shaders share:
// per-batch projection into the target (rsPosition), fixed-function
// lighting (rsLighting), culling as the program asked (rsProgramCulled),
// screen-space wide lines (rsLineQuad / rsLineAlpha) and hashing.
//
// The preamble also defines RS_STAGE_VERTEX / _GEOMETRY / _FRAGMENT and the
// pass's source (RS_SOURCE_TRIANGLES, _EDGES, _LINES, _POINTS, _FULLSCREEN).
#ifndef RESTYLE_GLSL
#define RESTYLE_GLSL

#include "frame_layout.h"

#ifndef RS_PARAM_SLOTS
#define RS_PARAM_SLOTS 1
#endif
#ifndef RS_TEXTURES
#define RS_TEXTURES
#endif

layout(set = 0, binding = 0, std140) uniform RsGlobalsBlock { RsGlobals rs; };
layout(set = 0, binding = 1, std140) uniform RsParamsBlock { vec4 rs_params[RS_PARAM_SLOTS]; };
layout(set = 0, binding = 2, std430) readonly buffer RsVertices { RsVertex rs_vertices[]; };
layout(set = 0, binding = 3, std430) readonly buffer RsBatches { RsBatch rs_batches[]; };
layout(set = 0, binding = 4, std430) readonly buffer RsStates { RsState rs_states[]; };
layout(set = 0, binding = 5, std430) readonly buffer RsEdges { RsEdge rs_edges[]; };
layout(set = 0, binding = 6, std430) readonly buffer RsEdgeList { uint rs_edge_list[]; };
layout(set = 0, binding = 7, std430) readonly buffer RsEdgeFlags { uint rs_frame_edge_flags[]; };
layout(push_constant) uniform RsPassBlock {
  uint edge_offset;  // this pass's first entry in rs_edge_list
  uint flags;        // bit 0: the GPU decides silhouettes
  uint edge_filter;  // RS_EDGE_* bits the pass draws
  uint repeat;       // instances drawn
  float depth_bias;  // window-depth units toward the eye
  uint index;        // the pass's number in the style
  uint cull;         // 0 none, 1 back, 2 front
  uint texture_slot; // program_textures passes: 1 + this draw's texture in the frame's (0: none)
} rs_pass;

RS_TEXTURES

// The program's texture of the draw (set 3, vk/program_textures.h): passes
// with program_textures = true draw a run of one texture at a time, with
// its set bound and rs_pass.texture_slot non-zero; white otherwise.
layout(set = 3, binding = 0) uniform sampler2D rs_program_texture;

// The G-buffer (eye-space normal, linear depth; see gbuffer.frag) of the
// style's target = "gbuffer" passes, for the passes after them: declared
// when the style has such a pass (set 2; its own passes do not see it).
#ifdef RS_GBUFFER
layout(set = 2, binding = 0) uniform sampler2D rsGBuffer;
#endif

const float RS_PI = 3.14159265358979;

// The geometry buffers hold object space (it stays resident while only the
// matrices change, frame_layout.h); these put it in eye space with this
// frame's matrices of the vertex's (or face's) batch. Read vertices and
// edges through them, not from rs_vertices / rs_edges directly.
vec3 rsEyePosition(RsVertex raw) {
  vec4 e = rs_batches[raw.info.x].to_eye * raw.position;
  return e.xyz / e.w;
}
// A unit eye-space normal from an object-space one of batch b (zero stays zero).
vec3 rsEyeNormal(vec3 n, uint b) {
  vec3 e = mat3(rs_batches[b].normal_to_eye) * n;
  float l = dot(e, e);
  return l > 0.0 ? e * inversesqrt(l) : vec3(0.0);
}
// Vertex i with its position (w = 1) and normal in eye space, as in the Frame.
RsVertex rsVertex(uint i) {
  RsVertex v = rs_vertices[i];
  v.position = vec4(rsEyePosition(v), 1.0);
  v.normal.xyz = rsEyeNormal(v.normal.xyz, v.info.x);
  return v;
}
// This frame's RS_EDGE_* flags of edge e.
uint rsEdgeFlags(uint e) { return (rs_frame_edge_flags[e >> 2] >> (8u * (e & 3u))) & 0xffu; }
// Edge e with its faces' normals in eye space and this frame's flags.
RsEdge rsEdge(uint e) {
  RsEdge ed = rs_edges[e];
  ed.n0.xyz = rsEyeNormal(ed.n0.xyz, ed.faces.x);
  ed.n1.xyz = rsEyeNormal(ed.n1.xyz, ed.faces.y);
  ed.info.w = rsEdgeFlags(e);
  return ed;
}

// Integer hash (lowbias32) and a float in [0, 1) from it.
uint rsHash(uint x) {
  x ^= x >> 16; x *= 0x7feb352du;
  x ^= x >> 15; x *= 0x846ca68bu;
  x ^= x >> 16;
  return x;
}
float rsHash01(uint x) { return float(rsHash(x) >> 8) * (1.0 / 16777216.0); }

// True when batch b's projection is orthographic (its last row is 0 0 0 1).
bool rsOrthographic(uint b) { return rs_batches[b].projection[3][3] == 1.0 && rs_batches[b].projection[2][3] == 0.0; }

// The eye-space direction toward the eye from an eye-space point.
vec3 rsViewDir(vec3 eye, uint b) { return rsOrthographic(b) ? vec3(0.0, 0.0, 1.0) : normalize(-eye); }

// GL's viewport and depth-range transform of batch b, expressed on clip
// coordinates (so clipping stays exact): clip space of the batch -> clip
// space of the whole target, where the program's window fills the target.
vec4 rsToTarget(vec4 clip, vec4 viewport, vec4 depth_range) {
  vec2 win = rs.window.xy;
  vec2 s = viewport.zw / win;
  vec2 o = (2.0 * viewport.xy + viewport.zw) / win - 1.0;
  float zs = 0.5 * (depth_range.y - depth_range.x);
  float zo = 0.5 * (depth_range.y + depth_range.x);
  return vec4(clip.xy * s + o * clip.w, clip.z * zs + zo * clip.w, clip.w);
}

// Pixels of the target per pixel of the program's window.
float rsPixelScale() { return rs.target.y / rs.window.y; }
// The program's glLineWidth / glPointSize for batch b, in target pixels.
float rsProgramLineWidth(uint b) { return rs_states[rs_batches[b].info.x].sizes.x * rsPixelScale(); }
float rsProgramPointSize(uint b) { return rs_states[rs_batches[b].info.x].sizes.y * rsPixelScale(); }

vec4 rsToTarget(vec4 clip, RsBatch b) { return rsToTarget(clip, b.viewport, b.depth_range); }

// Target clip coordinates -> pixels (x right, y up as in GL) and back.
vec2 rsToPixels(vec4 p) { return (p.xy / p.w * 0.5 + 0.5) * rs.target.xy; }
vec4 rsFromPixels(vec2 px, float z, float w) { return vec4((px * rs.target.zw * 2.0 - 1.0) * w, z, w); }

#ifdef RS_STAGE_VERTEX
out gl_PerVertex {
  vec4 gl_Position;
#ifdef RS_SOURCE_POINTS
  float gl_PointSize;
#endif
  float gl_ClipDistance[6];
};

// The position of an eye-space point of batch b in the target, with GL's
// six view-volume planes as clip distances and the pass's depth bias.
vec4 rsPosition(vec3 eye, uint b) {
  vec4 clip = rs_batches[b].projection * vec4(eye, 1.0);
  gl_ClipDistance[0] = clip.w + clip.x;
  gl_ClipDistance[1] = clip.w - clip.x;
  gl_ClipDistance[2] = clip.w + clip.y;
  gl_ClipDistance[3] = clip.w - clip.y;
  gl_ClipDistance[4] = clip.w + clip.z;  // the near plane
  gl_ClipDistance[5] = clip.w - clip.z;
  vec4 p = rsToTarget(clip, rs_batches[b].viewport, rs_batches[b].depth_range);
  p.z -= rs_pass.depth_bias * p.w;
  return p;
}

// The vertex an edge pass's vertex stands for: edge rs_edge_list[...], end
// gl_VertexIndex & 1.
uint rsEdgeOfVertex() { return rs_edge_list[rs_pass.edge_offset + uint(gl_VertexIndex) / 2u]; }
uint rsEdgeEndVertex(uint e) {
  RsEdge ed = rs_edges[e];
  return (gl_VertexIndex & 1) == 0 ? ed.info.x : ed.info.y;
}

// GL fixed-function lighting of one vertex (OpenGL 2.1 §2.14.1) under
// state s, for the front face (back = false) or the back face. color is the
// vertex colour (colour material). Reads the state buffer field by field:
// copying a whole RsState per vertex costs lavapipe dearly.
vec4 rsLighting(uint s, vec3 eye, vec3 n, vec4 color, bool back) {
  uvec4 flags = rs_states[s].flags;
  if ((flags.x & RS_ENABLE_LIGHTING) == 0u) return color;
  uint side = back ? 1u : 0u;
  vec4 m_ambient = rs_states[s].material[side].ambient;
  vec4 m_diffuse = rs_states[s].material[side].diffuse;
  vec4 m_specular = rs_states[s].material[side].specular;
  vec4 m_emission = rs_states[s].material[side].emission;
  float shininess = rs_states[s].material[side].shininess.x;
  uint cm = rs_states[s].color_material.x;
  if ((cm & (back ? RS_CM_BACK : RS_CM_FRONT)) != 0u) {
    if ((cm & RS_CM_AMBIENT) != 0u) m_ambient = color;
    if ((cm & RS_CM_DIFFUSE) != 0u) m_diffuse = color;
    if ((cm & RS_CM_SPECULAR) != 0u) m_specular = color;
    if ((cm & RS_CM_EMISSION) != 0u) m_emission = color;
  }
  if (back) n = -n;
  vec3 c = m_emission.rgb + m_ambient.rgb * rs_states[s].light_model_ambient.rgb;
  vec3 v = (flags.z & RS_STATE_LOCAL_VIEWER) != 0u ? normalize(-eye) : vec3(0.0, 0.0, 1.0);
  uint lights = flags.y;
  while (lights != 0u) {
    int i = findLSB(lights);
    lights &= lights - 1u;
    vec4 position = rs_states[s].lights[i].position;
    vec3 L;
    float att = 1.0;
    if (position.w != 0.0) {
      vec4 attenuation = rs_states[s].lights[i].attenuation;
      vec4 spot = rs_states[s].lights[i].spot;
      vec3 d = position.xyz / position.w - eye;
      float dist = length(d);
      L = d / max(dist, 1e-20);
      att = 1.0 / max(attenuation.x + attenuation.y * dist + attenuation.z * dist * dist, 1e-20);
      if (spot.w > -1.5) {
        float sd = dot(-L, normalize(spot.xyz));
        att *= sd < spot.w ? 0.0 : pow(max(sd, 0.0), attenuation.w);
      }
    } else {
      L = normalize(position.xyz);
    }
    float ndl = max(dot(n, L), 0.0);
    vec3 term = m_ambient.rgb * rs_states[s].lights[i].ambient.rgb + ndl * m_diffuse.rgb * rs_states[s].lights[i].diffuse.rgb;
    if (ndl > 0.0) {
      vec3 h = normalize(L + v);
      float ndh = max(dot(n, h), 0.0);
      term += (shininess > 0.0 ? pow(ndh, shininess) : 1.0) * m_specular.rgb * rs_states[s].lights[i].specular.rgb;
    }
    c += att * term;
  }
  return vec4(clamp(c, 0.0, 1.0), m_diffuse.a);
}
#endif

#ifdef RS_STAGE_GEOMETRY
in gl_PerVertex {
  vec4 gl_Position;
  float gl_ClipDistance[6];
} gl_in[];
out gl_PerVertex {
  vec4 gl_Position;
  float gl_ClipDistance[6];
};

// Varyings of a wide line for the fragment stage: x across (pixels from the
// centre line), y along (pixels from the first end), z length in pixels,
// w half the width in pixels.
layout(location = 14) noperspective out vec4 rs_line;
layout(location = 15) flat out vec2 rs_line_extend;  // x: pixels drawn past each end

// The quad that draws segment a-b (target clip coordinates, ca / cb their
// clip distances as rsPosition wrote them) width pixels wide, extended by
// extend pixels past each end plus a round cap, after clipping it against
// the near plane (never a divide by w <= 0): four corners in strip order,
// their clip distances (6 each) and their rs_line values. Returns false
// when nothing of it is in front of the eye.
bool rsLineQuad(vec4 rs_a, vec4 rs_b, float rs_ca[6], float rs_cb[6], float rs_width, float rs_extend,
                out vec4 rs_pos[4], out float rs_clip[24], out vec4 rs_out_line[4]) {
  // Locals are rs-prefixed: every style param is a #define and must not
  // rename them.
  float rs_na = rs_ca[4], rs_nb = rs_cb[4];
  if (rs_na < 0.0 && rs_nb < 0.0) return false;
  if (rs_na < 0.0 || rs_nb < 0.0) {
    float rs_t = rs_na / (rs_na - rs_nb);  // where the segment meets the near plane
    vec4 rs_m = mix(rs_a, rs_b, rs_t);
    float rs_cm[6];
    for (int i = 0; i < 6; ++i) rs_cm[i] = mix(rs_ca[i], rs_cb[i], rs_t);
    rs_cm[4] = 0.0;
    if (rs_na < 0.0) { rs_a = rs_m; rs_ca = rs_cm; } else { rs_b = rs_m; rs_cb = rs_cm; }
  }
  if (rs_a.w <= 0.0 || rs_b.w <= 0.0) return false;
  vec2 rs_sa = rsToPixels(rs_a), rs_sb = rsToPixels(rs_b);
  vec2 rs_d = rs_sb - rs_sa;
  float rs_len = length(rs_d);
  vec2 rs_dir = rs_len > 1e-4 ? rs_d / rs_len : vec2(1.0, 0.0);
  vec2 rs_nrm = vec2(-rs_dir.y, rs_dir.x);
  float rs_h = 0.5 * rs_width + 1.0;  // one pixel more for the anti-aliased sides
  float rs_cap = rs_h + rs_extend;
  // Window depth runs on past each end at the line's own slope, so a line
  // steep in depth keeps its caps in front of the surface it lies on.
  float rs_za = rs_a.z / rs_a.w, rs_zb = rs_b.z / rs_b.w;
  float rs_dz = rs_len > 1e-4 ? (rs_zb - rs_za) / rs_len : 0.0;
  for (int k = 0; k < 4; ++k) {
    bool rs_at_b = k >= 2;
    float rs_side = (k & 1) == 0 ? -1.0 : 1.0;
    vec2 rs_px = rs_at_b ? rs_sb + rs_dir * rs_cap : rs_sa - rs_dir * rs_cap;
    rs_px += rs_nrm * (rs_side * rs_h);
    vec4 rs_e = rs_at_b ? rs_b : rs_a;
    float rs_z = rs_at_b ? rs_zb + rs_dz * rs_cap : rs_za - rs_dz * rs_cap;
    rs_pos[k] = rsFromPixels(rs_px, clamp(rs_z, 0.0, 1.0) * rs_e.w, rs_e.w);
    for (int i = 0; i < 6; ++i) rs_clip[6 * k + i] = rs_at_b ? rs_cb[i] : rs_ca[i];
    rs_out_line[k] = vec4(rs_side * rs_h, rs_at_b ? rs_len + rs_cap : -rs_cap, rs_len, 0.5 * rs_width);
  }
  return true;
}

// The GPU's silhouette decision for edge e: its two faces' normals in this
// view face opposite ways.
bool rsSilhouetteGpu(uint e) {
  if ((rsEdgeFlags(e) & RS_EDGE_TWO_FACES) == 0u) return false;
  RsEdge ed = rsEdge(e);
  RsVertex v = rs_vertices[ed.info.x];
  vec3 view = rsViewDir(rsEyePosition(v), v.info.x);
  return dot(ed.n0.xyz, view) * dot(ed.n1.xyz, view) < 0.0;
}

// Whether an edge pass draws edge e: its CPU flags match the filter, or the
// GPU decides it is a silhouette when asked to.
bool rsEdgeSelected(uint e) {
  uint flags = rsEdgeFlags(e);
  if ((rs_pass.flags & 1u) == 0u) return (flags & rs_pass.edge_filter) != 0u;
  if ((flags & rs_pass.edge_filter & ~RS_EDGE_SILHOUETTE) != 0u) return true;
  return (rs_pass.edge_filter & RS_EDGE_SILHOUETTE) != 0u && rsSilhouetteGpu(e);
}
#endif

#ifdef RS_STAGE_FRAGMENT
// Coverage of a wide line's fragment: anti-aliased sides, round ends.
float rsLineAlpha(vec4 rs_l, vec2 rs_ext) {
  float rs_along = rs_l.y < -rs_ext.x ? -rs_ext.x - rs_l.y : (rs_l.y > rs_l.z + rs_ext.x ? rs_l.y - rs_l.z - rs_ext.x : 0.0);
  float rs_dist = length(vec2(rs_l.x, rs_along));
  return clamp(rs_l.w + 0.5 - rs_dist, 0.0, 1.0);
}

// Whether the program's own culling (glCullFace / glFrontFace of batch b)
// removes this fragment, and the style pass's.
bool rsFrontFacing(uint b) {
  bool cw = (rs_states[rs_batches[b].info.x].flags.z & RS_STATE_FRONT_CW) != 0u;
  return gl_FrontFacing != cw;
}
bool rsProgramCulled(uint b) {
  uvec4 flags = rs_states[rs_batches[b].info.x].flags;
  if ((flags.x & RS_ENABLE_CULL_FACE) == 0u) return false;
  bool front = rsFrontFacing(b);
  return front ? (flags.z & RS_STATE_CULL_FRONT) != 0u : (flags.z & RS_STATE_CULL_BACK) != 0u;
}
bool rsPassCulled(uint b) {
  if (rs_pass.cull == 0u) return false;
  return rsFrontFacing(b) == (rs_pass.cull == 2u);
}
#endif

#ifdef RS_STAGE_FRAGMENT
// The program's texel for state st at texcoord (its texture unit's, white
// without one), as the texture environment sees it.
vec4 rsProgramTexel(uint st, vec4 texcoord) {
  vec2 uv = texcoord.q != 0.0 ? texcoord.st / texcoord.q : texcoord.st;
  return texture(rs_program_texture, uv);
}

// The fixed-function texture environment of state st (its texture unit's) applied to
// the fragment colour cf (GL 1.5 table 3.22; GL_COMBINE as GL_MODULATE).
vec4 rsTextureEnv(uint st, vec4 cf, vec4 texcoord) {
  uvec4 t = rs_states[st].texture;
  if (t.x == 0u || rs_pass.texture_slot == 0u) return cf;
  vec4 ct = rsProgramTexel(st, texcoord);
  uint base = t.z;
  bool has_alpha = base == RS_BASE_RGBA || base == RS_BASE_ALPHA || base == RS_BASE_LUMINANCE_ALPHA ||
                   base == RS_BASE_INTENSITY;
  bool has_color = base != RS_BASE_ALPHA;
  vec4 cc = rs_states[st].texture_env_color;
  vec3 rgb = cf.rgb;
  float a = cf.a;
  if (t.y == RS_ENV_REPLACE) {
    if (has_color) rgb = ct.rgb;
    if (has_alpha) a = ct.a;
  } else if (t.y == RS_ENV_DECAL) {
    if (base == RS_BASE_RGB) rgb = ct.rgb;
    if (base == RS_BASE_RGBA) rgb = mix(cf.rgb, ct.rgb, ct.a);
  } else if (t.y == RS_ENV_BLEND) {
    if (has_color) rgb = mix(cf.rgb, cc.rgb, ct.rgb);
    if (base == RS_BASE_INTENSITY) a = mix(cf.a, cc.a, ct.a);
    else if (has_alpha) a = cf.a * ct.a;
  } else if (t.y == RS_ENV_ADD) {
    if (has_color) rgb = min(cf.rgb + ct.rgb, vec3(1.0));
    if (base == RS_BASE_INTENSITY) a = min(cf.a + ct.a, 1.0);
    else if (has_alpha) a = cf.a * ct.a;
  } else {
    if (has_color) rgb = cf.rgb * ct.rgb;
    if (has_alpha) a = cf.a * ct.a;
  }
  return vec4(rgb, a);
}

// Whether alpha a passes state st's alpha test.
bool rsAlphaTest(uint st, float a) {
  uint f = rs_states[st].texture.w;
  float r = rs_states[st].alpha_ref.x;
  switch (f) {
    case 0u: return false;
    case 1u: return a < r;
    case 2u: return a == r;
    case 3u: return a <= r;
    case 4u: return a > r;
    case 5u: return a != r;
    case 6u: return a >= r;
    default: return true;
  }
}
#endif

#endif
