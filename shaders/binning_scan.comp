#version 450
// binning stage, between the count and scatter passes: exclusive prefix sum of tile_count in
// one workgroup.  Each invocation scans a contiguous run of ceil(tiles / SCAN_WG_SIZE) tiles
// (<= 4096 at 16384x16384), then the run totals are scanned.
// Consumes: tile_count[] (entries per tile, and the TILE_HAS_SMALL mark).  Produces: tile_count[] overwritten with the first
// entry of each tile (the scatter cursors), tile_list[] (the non-empty tiles, in order, for
// shade), counters.bin_total and counters.tiles_nonempty.
#include "common.glsl"
layout(local_size_x = SCAN_WG_SIZE) in;

shared uint run_sum[SCAN_WG_SIZE];
shared uint run_nonempty[SCAN_WG_SIZE];

void main() {
    load_addresses();
    uint tiles = frame.tiles_x * frame.tiles_y;
    uint per = (tiles + SCAN_WG_SIZE - 1u) / SCAN_WG_SIZE;
    uint lane = gl_LocalInvocationID.x;
    uint begin = min(lane * per, tiles);
    uint end = min(begin + per, tiles);
    uint sum = 0u, nonempty = 0u;
    for (uint i = begin; i < end; ++i) {
        uint c = tile_count[i];
        sum += c & ~TILE_HAS_SMALL;
        nonempty += c != 0u ? 1u : 0u;  // bin entries or small triangles
    }
    run_sum[lane] = sum;
    run_nonempty[lane] = nonempty;
    barrier();
    if (lane == 0u) {
        uint acc = 0u, ne = 0u;
        for (uint i = 0u; i < SCAN_WG_SIZE; ++i) {
            uint s = run_sum[i];
            run_sum[i] = acc;
            acc += s;
            uint e = run_nonempty[i];
            run_nonempty[i] = ne;
            ne += e;
        }
        counters.bin_total = acc;
        counters.tiles_nonempty = ne;
    }
    barrier();
    uint acc = run_sum[lane];
    uint listed = run_nonempty[lane];
    for (uint i = begin; i < end; ++i) {
        uint c = tile_count[i];
        tile_count[i] = acc;
        acc += c & ~TILE_HAS_SMALL;
        if (c != 0u) tile_list[listed++] = i;
    }
}
