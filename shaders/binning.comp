#version 450
// binning stage, triangles touching at most SMALL_TRI_MAX_TILES tiles: one invocation each
// (triangles within one tile only mark it, see SKIP_SMALL_TRIANGLES).
// Consumes: raster[] (from setup).  Produces: tile_count[] (count pass), bins[] (scatter pass),
// and, in the count pass, large[]: the triangles left to binning_large.comp.
#include "common.glsl"
#include "raster.glsl"
#include "binning.glsl"
layout(local_size_x = WG_SIZE) in;

void main() {
    uint r = linear_group() * WG_SIZE + gl_LocalInvocationID.x;
    if (r >= min(counters.raster_count, frame.raster_capacity) || scatter_overflows()) return;
    RasterTri t = raster[r];
    ivec4 tr = tile_range(t);
    uint count = uint(tr.z - tr.x + 1) * uint(tr.w - tr.y + 1);
    if (count > SMALL_TRI_MAX_TILES) {
        if (mode == BINNING_COUNT) {
            uint slot = atomicAdd(counters.large_count, 1u);
            if (slot < frame.large_capacity) large[slot] = r;
        }
        return;
    }
    Edges e = edges_of(t);
    if (count == 1u && (frame.skips & SKIP_SMALL_TRIANGLES) != 0u) {
        // Small-triangle path: no bin entry; the tile is only marked, and fill reads the
        // triangle from raster[] directly.  Most tiles are marked many times: read first.
        uint tile = uint(tr.y) * frame.tiles_x + uint(tr.x);
        if (mode == BINNING_COUNT && (tile_count[tile] & TILE_HAS_SMALL) == 0u &&
            tile_touched(t, e, tr.x, tr.y)) {
            atomicOr(tile_count[tile], TILE_HAS_SMALL);
        }
        return;
    }
    for (int ty = tr.y; ty <= tr.w; ++ty) {
        for (int tx = tr.x; tx <= tr.z; ++tx) {
            if (tile_touched(t, e, tx, ty)) bin_emit(r, uint(ty) * frame.tiles_x + uint(tx));
        }
    }
}
