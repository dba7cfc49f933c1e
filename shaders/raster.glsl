// Integer edge functions of a RasterTri, shared by binning and fill.
// Coordinates are sub-pixel (8 bits) and below 2^24 in magnitude (guard band), so A and B are
// below 2^25 and every edge value A*(X - Xa) + B*(Y - Ya) below 2^51: exact in int64.

// Sub-pixel steps per pixel and half of it, as 64-bit edge-function operands.
const int64_t SUB_ONE = int64_t(SUBPIXEL_ONE);
const int64_t SUB_HALF = int64_t(SUBPIXEL_HALF);

// Pixels with a sample point inside the bounding box of a, b, c, clamped to the viewport's
// current band: (xmin, ymin, xmax, ymax), empty when min > max.  The samples of pixel x lie
// at x*ONE + [sample_box min, sample_box max] (with one sample, the centre x*ONE + HALF).
ivec4 pixel_bbox(ivec2 a, ivec2 b, ivec2 c) {
    ivec2 lo = min(a, min(b, c));
    ivec2 hi = max(a, max(b, c));
    // ceil((lo - max offset) / ONE) and floor((hi - min offset) / ONE); arithmetic shift floors.
    ivec2 plo = (lo - frame.sample_box.zw + SUBPIXEL_ONE - 1) >> SUBPIXEL_BITS;
    ivec2 phi = (hi - frame.sample_box.xy) >> SUBPIXEL_BITS;
    plo = max(plo, ivec2(0, int(frame.band_y0)));
    phi = min(phi, ivec2(int(frame.width) - 1, int(frame.band_y0 + frame.band_rows) - 1));
    return ivec4(plo, phi);
}

// The depth key of pixel (x, y)'s centre on a triangle with depth plane dp anchored at o
// (RasterTri.depth): (depth bits << 32 | id).  One expression for fill and setup's
// micro-triangle path, so that both give the same bits.  Rounding may push depth a hair outside
// [0, 1] at the clip planes; NaN goes last.
uint64_t depth_key(vec3 dp, vec2 o, int x, int y, uint64_t id) {
    precise float row = dp.y * (float(y) + 0.5 - o.y) + dp.z;
    precise float d = dp.x * (float(x) + 0.5 - o.x) + row;
    d = d >= 0.0 ? min(d, 1.0) : (d < 0.0 ? 0.0 : 1.0);
    return (uint64_t(floatBitsToUint(d)) << 32) | id;
}

// Component i belongs to the edge from vertex i to vertex i+1.  (Vectors, not arrays: Mesa
// 22.3's lavapipe miscompiles dynamically indexed local arrays of 64-bit integers.)
struct Edges {
    i64vec3 A;    // coefficient of X (= Ya - Yb)
    i64vec3 B;    // coefficient of Y (= Xb - Xa)
    i64vec3 C;    // value at the sub-pixel origin (0, 0), minus the fill-rule bias
};

// A pixel centre (X, Y) is covered when A X + B Y + C >= 0 for all three edges: C carries a
// bias of -1 on edges that are neither top (A == 0, B > 0: horizontal with the interior below)
// nor left (A > 0), which turns > 0 into >= 0 only on top-left edges (Vulkan's fill rule).
Edges edges_of(RasterTri r) {
    i64vec3 x = i64vec3(r.x0, r.x1, r.x2);
    i64vec3 y = i64vec3(r.y0, r.y1, r.y2);
    i64vec3 xn = x.yzx;  // the edge's end vertex
    i64vec3 yn = y.yzx;
    Edges e;
    e.A = y - yn;
    e.B = xn - x;
    i64vec3 bias = i64vec3(
        (e.A.x > 0l || (e.A.x == 0l && e.B.x > 0l)) ? 0l : 1l,
        (e.A.y > 0l || (e.A.y == 0l && e.B.y > 0l)) ? 0l : 1l,
        (e.A.z > 0l || (e.A.z == 0l && e.B.z > 0l)) ? 0l : 1l);
    e.C = -e.A * x - e.B * y - bias;
    return e;
}

// Tiles (tx0, ty0, tx1, ty1) of the band overlapped by the triangle's pixel bounding box.
ivec4 tile_range(RasterTri r) {
    return (r.bbox - ivec4(0, frame.band_y0, 0, frame.band_y0)) / int(TILE_SIZE);
}

// Image pixel of the top-left corner of tile (tx, ty) of the band.
ivec2 tile_origin(int tx, int ty) {
    return ivec2(tx, ty) * int(TILE_SIZE) + ivec2(0, frame.band_y0);
}

// Whether any sample point of tile (tx, ty) inside the triangle's bounding box can be covered:
// each edge is tested at the corner of the samples' box where it is largest.  Conservative,
// never misses.
bool tile_touched(RasterTri r, Edges e, int tx, int ty) {
    ivec2 p0 = max(tile_origin(tx, ty), r.bbox.xy);
    ivec2 p1 = min(tile_origin(tx, ty) + int(TILE_SIZE) - 1, r.bbox.zw);
    int64_t X0 = int64_t(p0.x) * SUB_ONE + frame.sample_box.x, X1 = int64_t(p1.x) * SUB_ONE + frame.sample_box.z;
    int64_t Y0 = int64_t(p0.y) * SUB_ONE + frame.sample_box.y, Y1 = int64_t(p1.y) * SUB_ONE + frame.sample_box.w;
    i64vec3 X = i64vec3(e.A.x > 0l ? X1 : X0, e.A.y > 0l ? X1 : X0, e.A.z > 0l ? X1 : X0);
    i64vec3 Y = i64vec3(e.B.x > 0l ? Y1 : Y0, e.B.y > 0l ? Y1 : Y0, e.B.z > 0l ? Y1 : Y0);
    return !any(lessThan(e.A * X + e.B * Y + e.C, i64vec3(0l)));
}
