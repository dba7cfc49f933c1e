#version 450
// setup stage, first pass: one invocation per input triangle.
// Consumes: indices (stored once per mesh), clip[] (from vertex), the segment's object (see
// StagePush) and objects[] (culling mode and material); with a wireframe, edges[] (polygon-edge
// bits) too.
// Produces (setup.glsl): for a triangle inside the near and far planes and the guard band (all
// but a few), its raster triangle with its depth plane and its entry in the triangle table
// tris[t - push.triangle_base]; for one that crosses them, its entry, marked for clipping, and
// its index in clip_list[], for setup_clip.comp.
// The cheapest tests come first, and clipping is another pipeline's: lavapipe runs both sides
// of every branch with a mask, so the rare clipping code inside this one would cost every
// triangle (it did: about half of this stage's time).  Nothing here is evaluated per triangle
// that shade can evaluate per visible pixel (the visibility buffer: shade rebuilds the
// barycentrics from the vertices).
#include "setup.glsl"
layout(local_size_x = WG_SIZE) in;

// The micro-triangle path (MICRO, one sample per pixel): a drawn triangle (a, b, c), oriented,
// whose pixel box `box` spans at most 2x2 pixels of one tile and whose vertices lie within
// MICRO_SPAN of each other is filled here, as fill would (the same edge functions and fill
// rule, the same depth key), with no raster triangle, bin entry or fill invocation; its tile is
// marked for shade.  Returns whether it took the path (counted by count_outcome).  The edge values are taken relative to
// the edge's first vertex, below 2^23 within MICRO_SPAN, so 32-bit integers are exact.
bool micro_triangle(uint t, ivec2 a, ivec2 b, ivec2 c, ivec4 box, vec3 dp) {
    ivec2 lo = min(a, min(b, c)), hi = max(a, max(b, c));
    ivec2 tile_lo = (box.xy - ivec2(0, int(frame.band_y0))) / int(TILE_SIZE);
    ivec2 tile_hi = (box.zw - ivec2(0, int(frame.band_y0))) / int(TILE_SIZE);
    if (box.z - box.x > 1 || box.w - box.y > 1 || any(greaterThan(hi - lo, ivec2(MICRO_SPAN))) ||
        tile_lo != tile_hi) return false;
    // Every invocation stores the same value, and binning's atomics come after: no atomic.
    tile_count[uint(tile_lo.y) * frame.tiles_x + uint(tile_lo.x)] = TILE_HAS_SMALL;
    if (push.mode == SETUP_TILES_ONLY) return true;  // visibility is in the depth buffer
    ivec3 x = ivec3(a.x, b.x, c.x), y = ivec3(a.y, b.y, c.y);
    ivec3 A = y - y.yzx;
    ivec3 B = x.yzx - x;
    // Vulkan's top-left rule, as edges_of (raster.glsl): > 0 becomes >= 0 on top and left edges.
    ivec3 top_left = ivec3(greaterThan(A, ivec3(0))) | (ivec3(equal(A, ivec3(0))) & ivec3(greaterThan(B, ivec3(0))));
    ivec3 bias = top_left - 1;
    vec2 o = box_centre(box);
    for (uint k = 0u; k < 4u; ++k) {
        ivec2 p = box.xy + ivec2(k & 1u, k >> 1u);
        ivec2 P = p * SUBPIXEL_ONE + SUBPIXEL_HALF;
        ivec3 e = A * (P.x - x) + B * (P.y - y) + bias;
        if (p.x <= box.z && p.y <= box.w && all(greaterThanEqual(e, ivec3(0)))) {
            atomicMin(depth_id[uint(p.y - int(frame.band_y0)) * frame.width + uint(p.x)], depth_key(dp, o, p.x, p.y, uint64_t(t)));
        }
    }
    return true;
}

// Sets up input triangle t, stored as triangle s, and returns its OUTCOME_*; `clipped` tells
// whether it went to the clipping pass, `micro` whether the micro path filled it.
uint setup_triangle(uint t, uint s, uvec2 segment_object, out bool clipped, out bool micro) {
    clipped = false;
    micro = false;
    uvec3 corners = tri_indices[s];  // one load (wide.glsl)
    // Stored vertex index -> the chunk slot where the vertex stage put this instance's copy.
    // Indices from push.vertex_split on lie beyond a seam, in the segment's second range.
    ivec3 delta = mix(ivec3(push.vertex_delta), ivec3(push.vertex_delta_high), greaterThanEqual(corners, uvec3(push.vertex_split)));
    uvec3 slot = uvec3(ivec3(corners) + delta);
    vec4 c0 = clip[slot.x];
    vec4 c1 = clip[slot.y];
    vec4 c2 = clip[slot.z];
    if (any(isnan(c0)) || any(isnan(c1)) || any(isnan(c2)) ||
        any(isinf(c0)) || any(isinf(c1)) || any(isinf(c2))) return OUTCOME_DEGENERATE;
    // Outside one clip plane entirely (the frustum's sides, or near or far): nothing to draw.
    uint o0 = outcode(c0), o1 = outcode(c1), o2 = outcode(c2);
    if ((o0 & o1 & o2) != 0u) return OUTCOME_FRUSTUM;
    // Off the view frustum's sides entirely (the guard band is wider): nothing to draw either.
    if ((frame.skips & SKIP_TRI_FRUSTUM) != 0u &&
        ((c0.x > c0.w && c1.x > c1.w && c2.x > c2.w) || (c0.x < -c0.w && c1.x < -c1.w && c2.x < -c2.w) ||
        (c0.y > c0.w && c1.y > c1.w && c2.y > c2.w) || (c0.y < -c0.w && c1.y < -c1.w && c2.y < -c2.w))) {
        return OUTCOME_FRUSTUM;
    }
    // With one object in the scene, its material and flags are uniforms (OBJECTS_VARY off);
    // with a segment of one object, loaded once per subgroup by main; else per-lane loads.
    uint object_flags, material;
    if (!OBJECTS_VARY) {
        material = frame.object_info.x;
        object_flags = frame.object_info.y;
    } else if (push.object != OBJECT_OF_VERTEX) {
        material = segment_object.x;
        object_flags = segment_object.y;
    } else {
        uint object = vertices[corners.x].object;
        object_flags = objects[object].flags;
        material = objects[object].material;
    }
    bool cull_back = (object_flags & OBJECT_CULL_BACK) != 0u;
    uint edge_bits = HAS_WIRE && frame.wire_mode != WIRE_OFF ? edges[s] << TRI_EDGE_SHIFT : 0u;
    bool cutout = (object_flags & OBJECT_CUTOUT) != 0u;
    uint info = (material << TRI_MATERIAL_SHIFT) | edge_bits | (cull_back ? TRI_CULL_BACK : 0u) |
        (cutout ? TRI_CUTOUT : 0u);
    uint local = t - push.triangle_base;
    if ((o0 | o1 | o2) != 0u) {
        // Crosses a plane: the clipping pass finishes it from its entry.
        clipped = true;
        store_record(local, slot, info);
        clip_list[append(APPEND_CLIP)] = local;
        return OUTCOME_DRAWN;
    }
    // The common case: nothing to clip, one raster triangle.
    ivec2 a = snap(c0), b = snap(c1), c = snap(c2);
    bool back = false;
    uint reason = OUTCOME_DEGENERATE, flags;
    ivec4 box = classify(a, b, c, cull_back, back, flags, reason);
    if (box.x > box.z) return reason;
    vec3 dp = depth_plane(c0, c1, c2, box_centre(box));
    // A cut-out's coverage needs its alpha test, which fill runs: never the micro path.
    micro = MICRO && !MULTISAMPLE && flags == 0u && !cutout && micro_triangle(t, a, b, c, box, dp);
    if (!micro) {
        store_raster(t, a, b, c, box, flags | (cutout ? RASTER_CUTOUT : 0u), dp);
        if (flags != 0u) return reason;  // measured only: shade never sees it
    }
    store_record(local, slot, info | (back ? TRI_BACK : 0u));
    return OUTCOME_DRAWN;
}

void main() {
    load_addresses();
    // The segment's object's material and flags, loaded before any branch at an index from
    // push constants alone, which lavapipe loads once per subgroup (see vertex.comp).
    uint segment = push.object == OBJECT_OF_VERTEX ? 0u : push.object;
    uvec2 segment_object = OBJECTS_VARY ? uvec2(objects[segment].material, objects[segment].flags) : uvec2(0u);
    uint k = linear_group() * WG_SIZE + gl_LocalInvocationID.x;
    // A segment of the scene (see StagePush): triangle id push.first + k, stored at
    // push.source + k.
    bool clipped = false, micro = false;
    uint outcome = k < push.count ? setup_triangle(push.first + k, push.source + k, segment_object, clipped, micro) : OUTCOME_NONE;
    // Every lane reaches here (no early return above), so the subgroup sums are complete.
    count_outcome(outcome, clipped, micro);
}
