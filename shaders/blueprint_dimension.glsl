// blueprint: which edges carry dimension lines (blueprint_dimension.geom
// draws them). An edge is chosen from its object's stable id and its end
// points in object space only, so the choice is the same in every frame
// however the object moves. Include after restyle.glsl.
#ifndef BLUEPRINT_DIMENSION_GLSL
#define BLUEPRINT_DIMENSION_GLSL

#ifndef dim_fraction
#define dim_fraction 0.25
#endif
#ifndef dim_min_length
#define dim_min_length 0.6
#endif
#ifndef dim_snap
#define dim_snap 0.05
#endif
#ifndef dim_offset
#define dim_offset 12.0
#endif
#ifndef dim_overshoot
#define dim_overshoot 4.0
#endif
#ifndef dim_gap
#define dim_gap 3.0
#endif
#ifndef dim_tick
#define dim_tick 4.0
#endif
#ifndef dim_min_pixels
#define dim_min_pixels 28.0
#endif
#ifndef dim_width
#define dim_width 1.0
#endif

// The snapping grid is offset by 0.2718 of a cell so that the round numbers
// programs put in their geometry (0.25, 0.5, 1.0, 0.125, ...) fall well
// inside cells, never on a boundary where float error from one frame to the
// next (about 1e-5 in object space for glxgears) could flip the cell.
uint blueprintSnapHash(vec3 p) {
  ivec3 q = ivec3(floor(p / dim_snap + 0.2718));
  return rsHash(uint(q.x) * 0x8da6b343u ^ rsHash(uint(q.y) * 0xd8163841u ^ rsHash(uint(q.z) * 0xcb1ab31fu)));
}

// Whether the edge from eye-space e0 to e1, drawn by batch b, carries a
// dimension line: its object-space length reaches dim_min_length and a hash
// of the object's stable id and the snapped end points (in either order)
// falls under dim_fraction. h: the hash (for choices that should follow it).
bool blueprintDimensionChosen(uint b, vec3 e0, vec3 e1, out uint h) {
  RsBatch bt = rs_batches[b];
  mat4 to_object = inverse(bt.modelview);
  vec3 p0 = (to_object * vec4(e0, 1.0)).xyz;
  vec3 p1 = (to_object * vec4(e1, 1.0)).xyz;
  h = rsHash((blueprintSnapHash(p0) + blueprintSnapHash(p1)) ^ rsHash(bt.info.w + 0x68e31da4u));
  return length(p1 - p0) >= dim_min_length && rsHash01(h) < dim_fraction;
}

#endif
