#version 450
// setup stage: one invocation per input triangle.
// Consumes: indices (stored once per mesh), clip[] (from vertex), the segment's object (see
// StagePush) and objects[] (culling mode and material); for flat materials world[] (from
// vertex), materials and lights.
// With a wireframe, edges[] (polygon-edge bits) too.
// Produces: raster[] (snapped, oriented fan triangles, appended at counters.raster_count) and
// interp[t - push.triangle_base] (perspective-correct interpolation and depth planes of input
// triangle t, its vertices' chunk slots, and the colour of a flat-shaded triangle).
// Follows the rasterization contract of src/raster.rs, steps 2-6, with `precise` wherever a
// value decides coverage.
#extension GL_KHR_shader_subgroup_arithmetic : require
#extension GL_KHR_shader_subgroup_ballot : require
#include "common.glsl"
#include "raster.glsl"
#include "lighting.glsl"
#include "wide.glsl"
layout(local_size_x = WG_SIZE) in;

// Signed distance to clip plane p, in the contract's order: near, far, left, right, top, bottom.
// The guard band (gx, gy) bounds every snapped coordinate (see GUARD_BAND_PX).
float plane_distance(vec4 c, uint p) {
    precise float d;
    float gx = frame.ndc_scale.z;
    float gy = frame.ndc_scale.w;
    if (p == 0u) d = c.z;
    else if (p == 1u) d = c.w - c.z;
    else if (p == 2u) d = gx * c.w + c.x;
    else if (p == 3u) d = gx * c.w - c.x;
    else if (p == 4u) d = gy * c.w + c.y;
    else d = gy * c.w - c.y;
    return d;
}

ivec2 snap(vec4 c) {
    precise float fx = (c.x / c.w + 1.0) * frame.ndc_scale.x;
    precise float fy = (c.y / c.w + 1.0) * frame.ndc_scale.y;
    return ivec2(roundEven(fx), roundEven(fy));
}

// A slot in raster[] for this lane's triangle: one atomic per subgroup for the lanes that
// append together (a hot global counter costs about 24 ns per atomic on lavapipe).  The lanes
// active here are those appending; the elected lane is the lowest active one, whose value
// subgroupBroadcastFirst hands to the others.
uint append_raster() {
    uvec4 lanes = subgroupBallot(true);
    uint base = 0u;
    if (subgroupElect()) base = atomicAdd(counters.raster_count, subgroupBallotBitCount(lanes));
    return subgroupBroadcastFirst(base) + subgroupBallotExclusiveBitCount(lanes);
}

// Contract step 5: culls a fan triangle or appends it to raster[].  Returns its
// pixel box, empty (min > max) when culled; sets `back` when it faces away, and `reason` to
// OUTCOME_BACKFACE when culled for that.  With a skip turned off (frame.skips), a triangle that
// skip would cull is appended anyway, flagged RASTER_DISCARD so that fill does all its work
// but writes nothing, and counts as culled.
ivec4 emit(uint t, ivec2 a, ivec2 b, ivec2 c, bool cull_back, inout bool back, inout uint reason) {
    const ivec4 culled = ivec4(0, 0, -1, -1);
    int64_t area = int64_t(b.x - a.x) * int64_t(c.y - a.y) - int64_t(b.y - a.y) * int64_t(c.x - a.x);
    uint flags = 0u;
    if (area > 0l) {
        back = true;
        if (cull_back) {                            // back-facing, one-sided material
            reason = OUTCOME_BACKFACE;
            if ((frame.skips & SKIP_BACKFACE) != 0u) return culled;
            flags = RASTER_DISCARD;
        }
    } else if (area < 0l) {
        ivec2 tmp = b; b = c; c = tmp;              // orient: interior has positive edge functions
    }
    ivec4 bb = pixel_bbox(a, b, c);
    if (area == 0l || bb.x > bb.z || bb.y > bb.w) { // zero area, or no sample point of the viewport
        if ((frame.skips & SKIP_DEGENERATE) != 0u) return culled;
        // Measured only: the pixels whose squares the vertices span.
        ivec2 lo = max(min(a, min(b, c)) >> SUBPIXEL_BITS, ivec2(0, int(frame.band_y0)));
        ivec2 hi = min(max(a, max(b, c)) >> SUBPIXEL_BITS,
                       ivec2(int(frame.width) - 1, int(frame.band_y0 + frame.band_rows) - 1));
        if (lo.x > hi.x || lo.y > hi.y) return culled;
        bb = ivec4(lo, hi);
        flags = RASTER_DISCARD;
    }
    uint slot = append_raster();
    // Two stores through the wide view (wide.glsl) instead of one per member.
    if (slot < frame.raster_capacity) {
        raster_wide[slot].coords_tri_flags = u64vec4(as_words(uvec4(ivec4(a, b))), as_words(uvec4(uvec2(ivec2(c)), t, flags)));
        raster_wide[slot].bbox = as_words(uvec4(bb));
    }
    return flags == 0u ? bb : culled;
}

// Interpolation planes of input triangle t (stored as triangle s, vertices in chunk slots
// `slot`), written to interp[t - push.triangle_base]: depth z/w and b_i/w are affine in screen space, so
// they are fitted through three points of the (clipped) triangle, in pixels relative to the
// first (well conditioned even for tiny triangles, unlike inverting the 3x3 matrix of clip
// positions in f32).  (pa, ba) is a clip position and its barycentrics in the input triangle.
void write_interp(uint t, uint s, uvec3 slot, vec4 pa, vec3 ba, vec4 pb, vec3 bb, vec4 pc, vec3 bc, ivec4 box, bool back,
                  uint material) {
    vec2 half_size = 0.5 * vec2(frame.width, frame.height);
    // Relative to the centre of the drawn pixels, to keep f32 cancellation small; the planes
    // are anchored at the point nearest to it, since a far anchor (a vertex 1e5 px away)
    // would cost digits when the planes are carried over to the origin.
    vec2 o = 0.5 * vec2(box.xy + box.zw + 1);
    vec2 qa = (pa.xy / pa.w + 1.0) * half_size;
    vec2 qb = (pb.xy / pb.w + 1.0) * half_size;
    vec2 qc = (pc.xy / pc.w + 1.0) * half_size;
    float da = distance(qa, o), db = distance(qb, o), dc = distance(qc, o);
    if (db < da && db <= dc) {
        vec4 p = pa; pa = pb; pb = pc; pc = p;
        vec3 b = ba; ba = bb; bb = bc; bc = b;
        vec2 q = qa; qa = qb; qb = qc; qc = q;
    } else if (dc < da && dc < db) {
        vec4 p = pa; pa = pc; pc = pb; pb = p;
        vec3 b = ba; ba = bc; bc = bb; bb = b;
        vec2 q = qa; qa = qc; qc = qb; qb = q;
    }
    vec2 q0 = qa;
    vec2 e1 = qb - q0;
    vec2 e2 = qc - q0;
    float inv_area = 1.0 / (e1.x * e2.y - e1.y * e2.x);
    // Values at the three points: (z/w, b0/w, b1/w, b2/w).
    vec4 fa = vec4(pa.z, ba) / pa.w;
    vec4 fb = vec4(pb.z, bb) / pb.w;
    vec4 fc = vec4(pc.z, bc) / pc.w;
    vec4 ddx = ((fb - fa) * e2.y - (fc - fa) * e1.y) * inv_area;
    vec4 ddy = ((fc - fa) * e1.x - (fb - fa) * e2.x) * inv_area;
    vec4 at_o = fa + ddx * (o.x - q0.x) + ddy * (o.y - q0.y);
    t -= push.triangle_base;
    uint edge_bits = HAS_WIRE && frame.wire_mode != WIRE_OFF ? edges[s] << INTERP_EDGE_SHIFT : 0u;
    uint flags = (back ? INTERP_BACK : 0u) | edge_bits;
    // Four 32-byte stores through the wide view (wide.glsl) instead of ten, one per member:
    // lavapipe pays per store instruction.  The flat colour is written below when used.
    interp_wide[t].origin_depth = u64vec4(as_words(vec4(o, 0.0, 0.0)), as_words(vec4(ddx.x, ddy.x, at_o.x, 0.0)));
    interp_wide[t].l0_l1 = u64vec4(as_words(vec4(ddx.y, ddy.y, at_o.y, 0.0)), as_words(vec4(ddx.z, ddy.z, at_o.z, 0.0)));
    interp_wide[t].l2_flat.xy = as_words(vec4(ddx.w, ddy.w, at_o.w, 0.0));
    interp_wide[t].tail = u64vec4(as_words(uvec4(material, flags, slot.x, slot.y)), as_words(uvec4(slot.z, 0u, 0u, 0u)));
    if (HAS_FLAT && materials[material].mode.x == SHADING_FLAT) {
        MaterialGpu m = materials[material];
        // One colour per triangle, evaluated here once instead of at every pixel: the equation
        // at the centroid with the face normal (counter-clockwise front; negated for back faces).
        vec3 p0 = world[slot.x].position.xyz, p1 = world[slot.y].position.xyz, p2 = world[slot.z].position.xyz;
        vec3 N = cross(p1 - p0, p2 - p0);
        float len = length(N);
        vec3 n = len > 0.0 ? (back ? -N : N) / len : vec3(0.0);
        interp[t].flat_color = vec4(illuminate(m, (p0 + p1 + p2) / 3.0, n), 1.0);
    }
}

// Sets up input triangle t, stored as triangle s, and returns its OUTCOME_*; `clipped` tells
// whether it needed clipping.
uint setup_triangle(uint t, uint s, out bool clipped) {
    clipped = false;
    uvec3 corners = tri_indices[s];  // one load (wide.glsl)
    uint i0 = corners.x, i1 = corners.y, i2 = corners.z;
    // Stored vertex index -> the chunk slot where the vertex stage put this instance's copy.
    // Indices from push.vertex_split on lie beyond a seam, in the segment's second range.
    uvec3 i = uvec3(i0, i1, i2);
    ivec3 delta = mix(ivec3(push.vertex_delta), ivec3(push.vertex_delta_high), greaterThanEqual(i, uvec3(push.vertex_split)));
    uvec3 slot = uvec3(ivec3(i) + delta);
    vec4 c0 = clip[slot.x];
    vec4 c1 = clip[slot.y];
    vec4 c2 = clip[slot.z];
    if (any(isnan(c0)) || any(isnan(c1)) || any(isnan(c2)) ||
        any(isinf(c0)) || any(isinf(c1)) || any(isinf(c2))) return OUTCOME_DEGENERATE;
    // Off the view frustum's sides entirely: nothing to draw (skips clipping work).
    if ((frame.skips & SKIP_TRI_FRUSTUM) != 0u &&
        ((c0.x > c0.w && c1.x > c1.w && c2.x > c2.w) || (c0.x < -c0.w && c1.x < -c1.w && c2.x < -c2.w) ||
        (c0.y > c0.w && c1.y > c1.w && c2.y > c2.w) || (c0.y < -c0.w && c1.y < -c1.w && c2.y < -c2.w))) {
        return OUTCOME_FRUSTUM;
    }
    // With one object in the scene, its material and flags are uniforms (OBJECTS_VARY off);
    // else per-lane loads.
    uint object_flags, material;
    if (!OBJECTS_VARY) {
        material = frame.object_info.x;
        object_flags = frame.object_info.y;
    } else {
        uint object = push.object == OBJECT_OF_VERTEX ? vertices[i0].object : push.object;
        object_flags = objects[object].flags;
        material = objects[object].material;
    }
    bool cull_back = (object_flags & OBJECT_CULL_BACK) != 0u;

    uint outside_any = 0u;
    for (uint p = 0u; p < 6u; ++p) {
        float d0 = plane_distance(c0, p), d1 = plane_distance(c1, p), d2 = plane_distance(c2, p);
        if (d0 < 0.0 && d1 < 0.0 && d2 < 0.0) return OUTCOME_FRUSTUM;  // rejected
        if (d0 < 0.0 || d1 < 0.0 || d2 < 0.0) outside_any |= 1u << p;
    }
    bool back = false;
    uint reason = OUTCOME_DEGENERATE;
    if (outside_any == 0u) {
        // The common case: nothing to clip, one raster triangle, no polygon arrays.
        ivec4 box = emit(t, snap(c0), snap(c1), snap(c2), cull_back, back, reason);
        if (box.x > box.z) return reason;
        write_interp(t, s, slot, c0, vec3(1, 0, 0), c1, vec3(0, 1, 0), c2, vec3(0, 0, 1), box, back, material);
        return OUTCOME_DRAWN;
    }
    clipped = true;

    // Sutherland-Hodgman against each crossed plane, in order, carrying the barycentrics of
    // each polygon vertex in the input triangle for the interpolation planes.
    vec4 poly[MAX_CLIP_VERTS];
    vec3 bary[MAX_CLIP_VERTS];
    poly[0] = c0; poly[1] = c1; poly[2] = c2;
    bary[0] = vec3(1, 0, 0); bary[1] = vec3(0, 1, 0); bary[2] = vec3(0, 0, 1);
    uint n = 3u;
    vec4 next_poly[MAX_CLIP_VERTS];
    vec3 next_bary[MAX_CLIP_VERTS];
    for (uint p = 0u; p < 6u; ++p) {
        if ((outside_any & (1u << p)) == 0u) continue;
        uint m = 0u;
        for (uint k = 0u; k < n; ++k) {
            uint k1 = (k + 1u) % n;
            float dc = plane_distance(poly[k], p);
            float dn = plane_distance(poly[k1], p);
            if (dc >= 0.0) {
                next_bary[m] = bary[k];
                next_poly[m++] = poly[k];
            }
            if ((dc >= 0.0) != (dn >= 0.0)) {
                // From the inside end toward the outside end, so both triangles sharing this
                // edge compute the same point.
                uint ia = dc >= 0.0 ? k : k1;
                uint ib = dc >= 0.0 ? k1 : k;
                vec4 a = poly[ia], b = poly[ib];
                float da = dc >= 0.0 ? dc : dn;
                float db = dc >= 0.0 ? dn : dc;
                precise float tt = da / (da - db);
                precise vec4 v = a + tt * (b - a);
                next_bary[m] = bary[ia] + tt * (bary[ib] - bary[ia]);
                next_poly[m++] = v;
            }
        }
        n = m;
        if (n < 3u) return OUTCOME_FRUSTUM;
        for (uint k = 0u; k < n; ++k) {
            poly[k] = next_poly[k];
            bary[k] = next_bary[k];
        }
    }

    // The fan (p0, p_k-1, p_k); the interpolation planes go through its largest triangle.
    ivec2 s0 = snap(poly[0]);
    ivec2 s1 = snap(poly[1]);
    ivec4 box = ivec4(int(frame.width), int(frame.height), -1, -1);
    vec2 q0 = poly[0].xy / poly[0].w;
    uint best = 2u;
    float best_area = -1.0;
    for (uint k = 2u; k < n; ++k) {
        ivec2 s2 = snap(poly[k]);
        ivec4 bb = emit(t, s0, s1, s2, cull_back, back, reason);
        s1 = s2;
        if (bb.x <= bb.z) box = ivec4(min(box.xy, bb.xy), max(box.zw, bb.zw));
        vec2 e1 = poly[k - 1u].xy / poly[k - 1u].w - q0;
        vec2 e2 = poly[k].xy / poly[k].w - q0;
        float area = abs(e1.x * e2.y - e1.y * e2.x);
        if (area > best_area) { best_area = area; best = k; }
    }
    if (box.x > box.z) return reason;  // nothing drawn: shade never reads interp[t]
    write_interp(t, s, slot, poly[0], bary[0], poly[best - 1u], bary[best - 1u], poly[best], bary[best], box, back, material);
    return OUTCOME_DRAWN;
}

// Adds this subgroup's total to a counter with one atomic: a single hot counter hit by every
// lane costs ~24 ns per atomic on lavapipe.
void count(uint value, uint which) {
    uint total = subgroupAdd(value);
    if (subgroupElect() && total > 0u) {
        if (which == OUTCOME_BACKFACE) atomicAdd(counters.culled_backface, total);
        else if (which == OUTCOME_FRUSTUM) atomicAdd(counters.culled_frustum, total);
        else if (which == OUTCOME_DEGENERATE) atomicAdd(counters.culled_degenerate, total);
        else atomicAdd(counters.clipped, total);
    }
}


void main() {
    load_addresses();
    uint k = linear_group() * WG_SIZE + gl_LocalInvocationID.x;
    // A segment of the scene (see StagePush): triangle id push.first + k, stored at
    // push.source + k.
    bool clipped = false;
    uint outcome = k < push.count ? setup_triangle(push.first + k, push.source + k, clipped) : OUTCOME_NONE;
    // Every lane reaches here (no early return above), so the subgroup sums are complete.
    count(outcome == OUTCOME_BACKFACE ? 1u : 0u, OUTCOME_BACKFACE);
    count(outcome == OUTCOME_FRUSTUM ? 1u : 0u, OUTCOME_FRUSTUM);
    count(outcome == OUTCOME_DEGENERATE ? 1u : 0u, OUTCOME_DEGENERATE);
    count(clipped ? 1u : 0u, OUTCOME_DRAWN);
}
