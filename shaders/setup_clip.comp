#version 450
// setup stage, clipping pass: one invocation per triangle that the first pass (setup.comp) found
// crossing the near or far plane or the guard band, after every segment's first pass.
// Consumes: clip_list[] and counters.clip_count, tris[] (the triangle's entry: its vertices'
// chunk slots, material and flags), clip[] (from vertex).
// Produces (setup.glsl): the raster triangles of the clipped polygon's fan, with their depth
// planes, and the triangle's entry again with its TRI_BACK flag.
#include "setup.glsl"
layout(local_size_x = WG_SIZE) in;

// Clips the triangle of table entry `local` and returns its OUTCOME_*.
uint clip_triangle(uint local) {
    uvec4 entry = as_uvec4(tris_wide[local].slots_info);
    uvec3 slot = entry.xyz;
    uint info = entry.w;
    uint t = local + push.triangle_base;
    bool cull_back = (info & TRI_CULL_BACK) != 0u;
    vec4 c0 = clip[slot.x];
    vec4 c1 = clip[slot.y];
    vec4 c2 = clip[slot.z];
    uint outside_any = outcode(c0) | outcode(c1) | outcode(c2);

    // Sutherland-Hodgman against each crossed plane, in order.
    vec4 poly[MAX_CLIP_VERTS];
    poly[0] = c0; poly[1] = c1; poly[2] = c2;
    uint n = 3u;
    vec4 next_poly[MAX_CLIP_VERTS];
    for (uint p = 0u; p < 6u; ++p) {
        if ((outside_any & (1u << p)) == 0u) continue;
        uint m = 0u;
        for (uint k = 0u; k < n; ++k) {
            uint k1 = (k + 1u) % n;
            float dc = plane_distance(poly[k], p);
            float dn = plane_distance(poly[k1], p);
            if (dc >= 0.0) next_poly[m++] = poly[k];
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
                next_poly[m++] = v;
            }
        }
        n = m;
        if (n < 3u) return OUTCOME_FRUSTUM;
        for (uint k = 0u; k < n; ++k) poly[k] = next_poly[k];
    }

    // The fan (p0, p_k-1, p_k).  Its depth plane goes through its largest triangle, anchored at
    // the centre of the polygon's pixel box and carried over to each fan triangle's own box.
    ivec2 lo = ivec2(0x7FFFFFFF), hi = ivec2(-0x7FFFFFFF);
    vec2 q0 = poly[0].xy / poly[0].w;
    uint best = 2u;
    float best_area = -1.0;
    for (uint k = 0u; k < n; ++k) {
        ivec2 sk = snap(poly[k]);
        lo = min(lo, sk);
        hi = max(hi, sk);
        if (k >= 2u) {
            vec2 e1 = poly[k - 1u].xy / poly[k - 1u].w - q0;
            vec2 e2 = poly[k].xy / poly[k].w - q0;
            float area = abs(e1.x * e2.y - e1.y * e2.x);
            if (area > best_area) { best_area = area; best = k; }
        }
    }
    ivec4 poly_box = pixel_bbox(lo, lo, hi);
    // A polygon whose box holds no sample point is culled by every fan triangle below; the
    // anchor is then unused.
    vec2 o = box_centre(poly_box);
    vec3 dp = depth_plane(poly[0], poly[best - 1u], poly[best], o);

    ivec2 s0 = snap(poly[0]);
    ivec2 s1 = snap(poly[1]);
    bool back = false, drawn = false;
    uint reason = OUTCOME_DEGENERATE;
    for (uint k = 2u; k < n; ++k) {
        ivec2 s2 = snap(poly[k]);
        ivec2 b = s1, c = s2;
        uint flags;
        ivec4 box = classify(s0, b, c, cull_back, back, flags, reason);
        s1 = s2;
        if (box.x > box.z) continue;
        vec2 of = box_centre(box);
        uint cut = (info & TRI_CUTOUT) != 0u ? RASTER_CUTOUT : 0u;
        store_raster(t, s0, b, c, box, flags | cut, vec3(dp.xy, dp.z + dp.x * (of.x - o.x) + dp.y * (of.y - o.y)));
        drawn = drawn || flags == 0u;
    }
    if (!drawn) return reason;  // nothing drawn: shade never sees the entry
    store_record(local, slot, info | (back ? TRI_BACK : 0u));
    return OUTCOME_DRAWN;
}

void main() {
    load_addresses();
    uint k = linear_group() * WG_SIZE + gl_LocalInvocationID.x;
    uint outcome = k < counters.clip_count ? clip_triangle(clip_list[k]) : OUTCOME_NONE;
    // Every lane reaches here (no early return above), so the subgroup sums are complete.
    count_outcome(outcome, false, false);
}
