#version 450
// binning stage, triangles touching at most SMALL_TRI_MAX_TILES tiles: one invocation each
// (triangles within one tile only mark it, see SKIP_SMALL_TRIANGLES).
// Consumes: raster[] (from setup).  Produces: tile_count[] (count pass), bins[] (scatter pass),
// and, in the count pass, large[] (the triangles left to binning_large.comp) and small[] (the
// triangles within one tile, left to fill's FILL_SMALL pass).
#extension GL_KHR_shader_subgroup_arithmetic : require
#extension GL_KHR_shader_subgroup_ballot : require
#include "common.glsl"
#include "raster.glsl"
#include "wide.glsl"
#include "binning.glsl"
layout(local_size_x = WG_SIZE) in;

// Bins raster triangle r; returns whether it takes the small-triangle path instead.
bool bin_triangle(uint r) {
    RasterTri t = load_raster(r);
    ivec4 tr = tile_range(t);
    uint count = uint(tr.z - tr.x + 1) * uint(tr.w - tr.y + 1);
    if (count > SMALL_TRI_MAX_TILES) {
        if (push.mode == BINNING_COUNT) {
            uint slot = atomicAdd(counters.large_count, 1u);
            if (slot < frame.large_capacity) large[slot] = r;
        }
        return false;
    }
    Edges e = edges_of(t);
    if (count == 1u && (frame.skips & SKIP_SMALL_TRIANGLES) != 0u) {
        // Small-triangle path: no bin entry; the tile is only marked, and the triangle is
        // listed for fill.
        uint tile = uint(tr.y) * frame.tiles_x + uint(tr.x);
        if (push.mode == BINNING_COUNT && tile_touched(t, e, tr.x, tr.y)) {
            atomicOr(tile_count[tile], TILE_HAS_SMALL);
        }
        return true;
    }
    for (int ty = tr.y; ty <= tr.w; ++ty) {
        for (int tx = tr.x; tx <= tr.z; ++tx) {
            if (tile_touched(t, e, tx, ty)) bin_emit(r, uint(ty) * frame.tiles_x + uint(tx));
        }
    }
    return false;
}

void main() {
    load_addresses();
    uint r = linear_group() * WG_SIZE + gl_LocalInvocationID.x;
    bool valid = r < min(counters.raster_count, frame.raster_capacity) && !scatter_overflows();
    bool small_tri = valid && bin_triangle(r);
    if (push.mode == BINNING_COUNT) {
        // Appended with one atomic per subgroup (every lane reaches here): a hot global
        // counter costs ~24 ns per atomic on lavapipe.
        uint n = subgroupAdd(small_tri ? 1u : 0u);
        uint base = 0u;
        if (subgroupElect() && n > 0u) base = atomicAdd(counters.small_count, n);
        uint slot = subgroupBroadcastFirst(base) + subgroupExclusiveAdd(small_tri ? 1u : 0u);
        if (small_tri && slot < frame.raster_capacity) small[slot] = r;
    }
}
