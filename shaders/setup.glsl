// Shared by the two passes of the setup stage (setup.comp, every input triangle, and
// setup_clip.comp, the few that cross the near or far plane or the guard band): clip-plane
// distances, snapping, culling and the records they write.
// Produces: raster[] (snapped, oriented triangles with their depth planes, appended at
// counters.raster_count), tris[] (the visibility buffer's triangle table: what shade needs of a
// drawn triangle) and clip_list[] (triangles left to setup_clip.comp).
// Follows the rasterization contract of src/raster.rs, steps 2-6, with `precise` wherever a
// value decides coverage.
#extension GL_KHR_shader_subgroup_arithmetic : require
#extension GL_KHR_shader_subgroup_ballot : require
#include "common.glsl"
#include "raster.glsl"
#include "lighting.glsl"
#include "wide.glsl"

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

// Bit p set: clip position c lies outside plane p (plane_distance < 0), for the six planes at
// once (the same comparisons, without the branch on p).
uint outcode(vec4 c) {
    float gx = frame.ndc_scale.z;
    float gy = frame.ndc_scale.w;
    precise float gxw = gx * c.w;
    precise float gyw = gy * c.w;
    precise float far = c.w - c.z;
    precise float left = gxw + c.x;
    precise float right = gxw - c.x;
    precise float top = gyw + c.y;
    precise float bottom = gyw - c.y;
    return (c.z < 0.0 ? 1u : 0u) | (far < 0.0 ? 2u : 0u) | (left < 0.0 ? 4u : 0u) |
           (right < 0.0 ? 8u : 0u) | (top < 0.0 ? 16u : 0u) | (bottom < 0.0 ? 32u : 0u);
}

ivec2 snap(vec4 c) {
    precise float fx = (c.x / c.w + 1.0) * frame.ndc_scale.x;
    precise float fy = (c.y / c.w + 1.0) * frame.ndc_scale.y;
    return ivec2(roundEven(fx), roundEven(fy));
}

// Which counter append() bumps.
const uint APPEND_RASTER = 0u;
const uint APPEND_CLIP = 1u;

// A slot at the end of raster[] or clip_list[] for this lane's entry: one atomic per subgroup
// for the lanes that append together (a hot global counter costs about 24 ns per atomic on
// lavapipe).  The lanes active here are those appending; the elected lane is the lowest active
// one, whose value subgroupBroadcastFirst hands to the others.
uint append(uint which) {
    uvec4 lanes = subgroupBallot(true);
    uint base = 0u;
    if (subgroupElect()) {
        uint n = subgroupBallotBitCount(lanes);
        if (which == APPEND_RASTER) base = atomicAdd(counters.raster_count, n);
        else base = atomicAdd(counters.clip_count, n);
    }
    return subgroupBroadcastFirst(base) + subgroupBallotExclusiveBitCount(lanes);
}

// Contract step 5 for one snapped triangle (a, b, c): orients it (b and c swapped so that its
// interior has positive edge functions), sets `back` when it faces away, and returns its pixel
// box, empty (min > max) when it is culled, with `reason` then its OUTCOME_*.  `flags` gets
// RASTER_DISCARD for a triangle that a skip turned off (frame.skips) would cull: it is appended
// anyway, so that fill does all its work but writes nothing, and counts as culled.
ivec4 classify(ivec2 a, inout ivec2 b, inout ivec2 c, bool cull_back, inout bool back, out uint flags,
               inout uint reason) {
    const ivec4 culled = ivec4(0, 0, -1, -1);
    flags = 0u;
    int64_t area = int64_t(b.x - a.x) * int64_t(c.y - a.y) - int64_t(b.y - a.y) * int64_t(c.x - a.x);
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
    return bb;
}

// The centre of pixel box `box`, where a raster triangle's depth plane is anchored (fill takes
// the same point from the stored box: depth_origin in wide.glsl).
vec2 box_centre(ivec4 box) {
    return 0.5 * vec2(box.xy + box.zw + 1);
}

// The depth plane z/w = x (px - o.x) + y (py - o.y) + z through the clip positions pa, pb, pc
// (z/w is affine in screen space), fitted in pixels relative to the first point after the one
// nearest to o is made first: well conditioned even for tiny triangles, unlike inverting the
// 3x3 matrix of clip positions in f32, and a far anchor (a vertex 1e5 px away) would cost
// digits when the plane is carried over to o.
vec3 depth_plane(vec4 pa, vec4 pb, vec4 pc, vec2 o) {
    vec2 half_size = 0.5 * vec2(frame.width, frame.height);
    vec2 qa = (pa.xy / pa.w + 1.0) * half_size;
    vec2 qb = (pb.xy / pb.w + 1.0) * half_size;
    vec2 qc = (pc.xy / pc.w + 1.0) * half_size;
    float fa = pa.z / pa.w, fb = pb.z / pb.w, fc = pc.z / pc.w;
    float da = distance(qa, o), db = distance(qb, o), dc = distance(qc, o);
    if (db < da && db <= dc) {
        vec2 q = qa; qa = qb; qb = qc; qc = q;
        float f = fa; fa = fb; fb = fc; fc = f;
    } else if (dc < da && dc < db) {
        vec2 q = qa; qa = qc; qc = qb; qb = q;
        float f = fa; fa = fc; fc = fb; fb = f;
    }
    vec2 e1 = qb - qa;
    vec2 e2 = qc - qa;
    float inv_area = 1.0 / (e1.x * e2.y - e1.y * e2.x);
    float ddx = ((fb - fa) * e2.y - (fc - fa) * e1.y) * inv_area;
    float ddy = ((fc - fa) * e1.x - (fb - fa) * e2.x) * inv_area;
    return vec3(ddx, ddy, fa + ddx * (o.x - qa.x) + ddy * (o.y - qa.y));
}

// Appends raster triangle (a, b, c) of input triangle t, with pixel box bb, RASTER_* flags and
// depth plane dp (anchored at the box's centre), in two 32-byte stores through the wide view
// (wide.glsl) instead of one per member.
void store_raster(uint t, ivec2 a, ivec2 b, ivec2 c, ivec4 bb, uint flags, vec3 dp) {
    uint slot = append(APPEND_RASTER);
    if (slot < frame.raster_capacity) {
        raster_wide[slot].coords_tri_flags = u64vec4(as_words(uvec4(ivec4(a, b))), as_words(uvec4(uvec2(ivec2(c)), t, flags)));
        raster_wide[slot].bbox_depth = u64vec4(as_words(uvec4(bb)), as_words(vec4(dp, 0.0)));
    }
}

// Writes entry `local` (triangle id - push.triangle_base) of the triangle table: its vertices'
// chunk slots and TRI_* info, in one store.
void store_record(uint local, uvec3 slot, uint info) {
    tris_wide[local].slots_info = as_words(uvec4(slot, info));
}

// What count() adds to besides the culling outcomes (OUTCOME_BACKFACE, _FRUSTUM and
// _DEGENERATE): triangles sent to the clipping pass, and triangles the micro path filled.
const uint COUNT_CLIPPED = OUTCOME_DRAWN;
const uint COUNT_MICRO = OUTCOME_NONE;

// Adds this subgroup's total to a counter with one atomic: a single hot counter hit by every
// lane costs ~24 ns per atomic on lavapipe.
void count(uint value, uint which) {
    uint total = subgroupAdd(value);
    if (subgroupElect() && total > 0u) {
        if (which == OUTCOME_BACKFACE) atomicAdd(counters.culled_backface, total);
        else if (which == OUTCOME_FRUSTUM) atomicAdd(counters.culled_frustum, total);
        else if (which == OUTCOME_DEGENERATE) atomicAdd(counters.culled_degenerate, total);
        else if (which == COUNT_MICRO) atomicAdd(counters.micro_count, total);
        else atomicAdd(counters.clipped, total);
    }
}

// Counts a lane's outcome (every lane of the subgroup must reach here, so that the sums are
// complete); `clipped`: the triangle went to the clipping pass; `micro`: the micro path
// filled it.
void count_outcome(uint outcome, bool clipped, bool micro) {
    count(outcome == OUTCOME_BACKFACE ? 1u : 0u, OUTCOME_BACKFACE);
    count(outcome == OUTCOME_FRUSTUM ? 1u : 0u, OUTCOME_FRUSTUM);
    count(outcome == OUTCOME_DEGENERATE ? 1u : 0u, OUTCOME_DEGENERATE);
    count(clipped ? 1u : 0u, COUNT_CLIPPED);
    if (MICRO) count(micro ? 1u : 0u, COUNT_MICRO);
}
