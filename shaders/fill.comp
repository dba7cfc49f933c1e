#version 450
// fill stage: one invocation per bin entry, i.e. per (triangle, tile) pair, then (mode
// FILL_SMALL) one per raster triangle within one tile (small[], from binning).
// Consumes: bins[] (from binning), raster[] (snapped triangles and their depth planes, from
// setup).
// Produces: depth_id[]: per sample the atomicMin of (depth bits << 32 | triangle id).  Depth is
// a non-negative float, whose bits order like the values, so the minimum is the nearest surface
// and equal depths go to the smaller id, whatever order the invocations run in.  With several
// samples per pixel (FrameUniforms.samples) a pixel's samples are contiguous in the buffer,
// and each is tested like a pixel centre, at its own position.  A cut-out's covered samples
// are kept only where its alpha test passes (cutout.glsl).
#include "common.glsl"
#include "raster.glsl"
#include "wide.glsl"
#include "texture.glsl"
#include "barycentric.glsl"
#include "cutout.glsl"
layout(local_size_x = WG_SIZE) in;
// Several samples per pixel (the renderer creates both variants: lavapipe runs both sides of a
// branch, so a branch on FrameUniforms.samples would cost the one-sample path the other's code).
layout(constant_id = SPEC_MULTISAMPLE) const bool MULTISAMPLE = true;

// Narrows [x0, x1] to the pixels x of a row where the edge value e(x) = 256 A x + K >= 0, with
// K = ox A + R, ox the sample's x offset in the pixel (128: the centre) and R = B*Y + C the
// row's part of the edge function.  The crossing is estimated
// in f32, then settled with exact int64 edge values, so the span is exact; the estimate only
// replaces the 64-bit divisions, which lavapipe runs one lane at a time.  The settling loops run
// at most TILE_SIZE + 1 times (the range is one tile row), in practice once or twice.
void span(int64_t A, int64_t R, int64_t ox, inout int64_t x0, inout int64_t x1) {
    if (x0 > x1) return;
    int64_t K = A * ox + R;
    int64_t step = A * SUB_ONE;
    if (A == 0l) {
        if (K < 0l) x1 = x0 - 1l;  // horizontal edge: the row is outside
        return;
    }
    float crossing = -float(K) / float(step);
    if (A > 0l) {
        // The first x inside.
        int64_t x = int64_t(clamp(ceil(crossing), float(x0), float(x1 + 1l)));
        while (x <= x1 && step * x + K < 0l) ++x;
        while (x > x0 && step * (x - 1l) + K >= 0l) --x;
        x0 = x;
    } else {
        // The last x inside.
        int64_t x = int64_t(clamp(floor(crossing), float(x0 - 1l), float(x1)));
        while (x >= x0 && step * x + K < 0l) --x;
        while (x < x1 && step * (x + 1l) + K >= 0l) ++x;
        x1 = x;
    }
}


void fill(RasterTri r, ivec2 lo, ivec2 hi);
void fill_samples(RasterTri r, ivec2 lo, ivec2 hi);

void main() {
    load_addresses();
    uint k = linear_group() * WG_SIZE + gl_LocalInvocationID.x;
    if (push.mode == FILL_SMALL) {
        // The small-triangle path: raster triangles within one tile, listed by binning.
        if (k >= min(counters.small_count, frame.raster_capacity)) return;
        RasterTri r = load_raster(small[k]);
        if (MULTISAMPLE) fill_samples(r, r.bbox.xy, r.bbox.zw);
        else fill(r, r.bbox.xy, r.bbox.zw);
        return;
    }
    if (k >= counters.bin_total || counters.bin_total > frame.bin_capacity) return;
    uvec2 entry = bins[k];
    RasterTri r = load_raster(entry.x);
    int tx = int(entry.y % frame.tiles_x), ty = int(entry.y / frame.tiles_x);
    ivec2 lo = max(tile_origin(tx, ty), r.bbox.xy);
    ivec2 hi = min(tile_origin(tx, ty) + int(TILE_SIZE) - 1, r.bbox.zw);
    if (MULTISAMPLE) fill_samples(r, lo, hi);
    else fill(r, lo, hi);
}

// Writes the pixels of [lo, hi] (one tile at most) that r covers, one sample per pixel (its
// centre).
void fill(RasterTri r, ivec2 lo, ivec2 hi) {
    Edges e = edges_of(r);
    vec2 origin = depth_origin(r);
    vec3 dp = r.depth.xyz;
    uint64_t id = uint64_t(r.tri);
    bool write = (r.flags & RASTER_DISCARD) == 0u;  // else measured only (a skip turned off)
    bool cut = ALPHA_TEST && (r.flags & RASTER_CUTOUT) != 0u;
    CutoutTri ct;
    if (cut) ct = cutout_tri(r.tri);
    // A tile the triangle covers entirely needs no spans: edge functions are affine, so their
    // minimum over the pixel rectangle [lo, hi] is at a corner.
    bool covered = false;
    if ((frame.skips & SKIP_COVERED_TILES) != 0u) {
        i64vec3 X0 = e.A * (int64_t(lo.x) * SUB_ONE + SUB_HALF), X1 = e.A * (int64_t(hi.x) * SUB_ONE + SUB_HALF);
        i64vec3 Y0 = e.B * (int64_t(lo.y) * SUB_ONE + SUB_HALF) + e.C, Y1 = e.B * (int64_t(hi.y) * SUB_ONE + SUB_HALF) + e.C;
        i64vec3 m = min(min(X0 + Y0, X1 + Y0), min(X0 + Y1, X1 + Y1));
        covered = all(greaterThanEqual(m, i64vec3(0l)));
    }

    for (int y = lo.y; y <= hi.y; ++y) {
        // The span of row y, exactly: for each edge, A*(256x + 128) + (B*Y + C) >= 0 solved
        // for the integer x.
        int64_t Y = int64_t(y) * SUB_ONE + SUB_HALF;
        int64_t x0 = int64_t(lo.x), x1 = int64_t(hi.x);
        if (!covered) {
            i64vec3 R = e.B * Y + e.C;
            span(e.A.x, R.x, SUB_HALF, x0, x1);
            span(e.A.y, R.y, SUB_HALF, x0, x1);
            span(e.A.z, R.z, SUB_HALF, x0, x1);
        }
        uint base = (uint(y) - frame.band_y0) * frame.width;  // the buffer holds the band only
        for (int x = int(x0); x <= int(x1); ++x) {
            if (cut && !cutout_keeps(ct, vec2(x, y) + 0.5)) continue;
            uint64_t key = depth_key(dp, origin, x, y, id);
            if (write) atomicMin(depth_id[base + uint(x)], key);
        }
    }
}

// Sample s's offset from its pixel's top-left corner in sub-pixel steps (exact: multiples of
// 1/16 px).
ivec2 sample_step(uint s) {
    return ivec2(sample_grid_position(s)) * (SUBPIXEL_ONE / int(SAMPLE_GRID));
}

// Writes the samples of the pixels of [lo, hi] (one tile at most) that r covers, with several
// samples per pixel: a pixel's samples are together in depth_id[].  Each row is narrowed once,
// to the pixels where some sample can be inside (each edge taken at the sample offset where it
// is largest), then each sample of those pixels is tested with its exact edge values.
void fill_samples(RasterTri r, ivec2 lo, ivec2 hi) {
    Edges e = edges_of(r);
    vec2 origin = depth_origin(r);
    vec3 dp = r.depth.xyz;
    uint64_t id = uint64_t(r.tri);
    bool write = (r.flags & RASTER_DISCARD) == 0u;  // else measured only (a skip turned off)
    bool cut = ALPHA_TEST && (r.flags & RASTER_CUTOUT) != 0u;
    CutoutTri ct;
    if (cut) ct = cutout_tri(r.tri);
    uint n = frame.samples;
    ivec4 sb = frame.sample_box;
    // Every sample of the pixels [lo, hi] inside: the edge functions' minimum over the box of
    // the samples is at a corner.
    bool covered = false;
    if ((frame.skips & SKIP_COVERED_TILES) != 0u) {
        i64vec3 X0 = e.A * (int64_t(lo.x) * SUB_ONE + sb.x), X1 = e.A * (int64_t(hi.x) * SUB_ONE + sb.z);
        i64vec3 Y0 = e.B * (int64_t(lo.y) * SUB_ONE + sb.y) + e.C, Y1 = e.B * (int64_t(hi.y) * SUB_ONE + sb.w) + e.C;
        i64vec3 m = min(min(X0 + Y0, X1 + Y0), min(X0 + Y1, X1 + Y1));
        covered = all(greaterThanEqual(m, i64vec3(0l)));
    }
    // Per edge, the largest A ox + B oy over the samples: a pixel whose corner value plus it is
    // negative has no sample inside that edge.
    i64vec3 reach = i64vec3(-(1l << 62));
    for (uint s = 0u; s < n; ++s) {
        ivec2 o = sample_step(s);
        reach = max(reach, e.A * int64_t(o.x) + e.B * int64_t(o.y));
    }
    for (int y = lo.y; y <= hi.y; ++y) {
        int64_t Y = int64_t(y) * SUB_ONE;  // the row's top edge
        int64_t x0 = int64_t(lo.x), x1 = int64_t(hi.x);
        if (!covered) {
            i64vec3 R = e.B * Y + e.C + reach;
            span(e.A.x, R.x, 0l, x0, x1);
            span(e.A.y, R.y, 0l, x0, x1);
            span(e.A.z, R.z, 0l, x0, x1);
        }
        uint base = (uint(y) - frame.band_y0) * frame.width;  // the buffer holds the band only
        // The edge values at the top-left corner of pixel x0.
        i64vec3 corner = e.A * (x0 * SUB_ONE) + e.B * Y + e.C;
        for (int x = int(x0); x <= int(x1); ++x) {
            for (uint s = 0u; s < n; ++s) {
                ivec2 o = sample_step(s);
                i64vec3 v = corner + e.A * int64_t(o.x) + e.B * int64_t(o.y);
                if (!covered && any(lessThan(v, i64vec3(0l)))) continue;
                // The sample's position in pixels, exact; the origin taken off after it is
                // added, in the one-sample path's order of operations.
                vec2 at = vec2(o) / float(SUBPIXEL_ONE);
                if (cut && !cutout_keeps(ct, vec2(x, y) + at)) continue;
                float d = dp.x * (float(x) + at.x - origin.x) + (dp.y * (float(y) + at.y - origin.y) + dp.z);
                d = d >= 0.0 ? min(d, 1.0) : (d < 0.0 ? 0.0 : 1.0);
                uint64_t key = (uint64_t(floatBitsToUint(d)) << 32) | id;
                if (write) atomicMin(depth_id[(base + uint(x)) * n + s], key);
            }
            corner += e.A * SUB_ONE;
        }
    }
}
