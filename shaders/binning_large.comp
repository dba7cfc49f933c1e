#version 450
// binning stage, triangles touching more than SMALL_TRI_MAX_TILES tiles: one workgroup each,
// its invocations striding over the tiles, so no invocation loops more than
// tiles / WG_SIZE <= 16384 times even at 16384x16384 (lavapipe stops invocations at 65,535).
// Consumes: large[], raster[].  Produces: tile_count[] (count pass), bins[] (scatter pass).
#include "common.glsl"
#include "raster.glsl"
#include "wide.glsl"
#include "binning.glsl"
layout(local_size_x = WG_SIZE) in;

void main() {
    load_addresses();
    uint k = linear_group();
    if (k >= min(counters.large_count, frame.large_capacity) || scatter_overflows()) return;
    uint r = large[k];
    RasterTri t = load_raster(r);
    ivec4 tr = tile_range(t);
    uint w = uint(tr.z - tr.x + 1);
    uint count = w * uint(tr.w - tr.y + 1);
    Edges e = edges_of(t);
    for (uint i = gl_LocalInvocationID.x; i < count; i += WG_SIZE) {
        int tx = tr.x + int(i % w);
        int ty = tr.y + int(i / w);
        if (tile_touched(t, e, tx, ty)) bin_emit(r, uint(ty) * frame.tiles_x + uint(tx));
    }
}
