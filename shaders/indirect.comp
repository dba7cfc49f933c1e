#version 450
// Helper of the setup, binning and fill stages: turns a counter written by the previous pass into
// indirect dispatch arguments, folding more than MAX_GROUPS_X workgroups into a second axis.
// Consumes: counters.{clip_count, raster_count, large_count, bin_total, tiles_nonempty}.
// Produces: counters.args_*.
#include "common.glsl"
layout(local_size_x = 1) in;

uvec4 fold(uint groups) {
    uint y = (groups + MAX_GROUPS_X - 1u) / MAX_GROUPS_X;
    uint x = y > 1u ? MAX_GROUPS_X : groups;
    return uvec4(x, max(y, 1u), 1u, 0u);
}

void main() {
    load_addresses();
    if (push.mode == INDIRECT_RASTER) {
        uint n = min(counters.raster_count, frame.raster_capacity);
        counters.args_raster = fold((n + WG_SIZE - 1u) / WG_SIZE);
    } else if (push.mode == INDIRECT_LARGE) {
        // One workgroup per large triangle.
        counters.args_large = fold(min(counters.large_count, frame.large_capacity));
    } else if (push.mode == INDIRECT_SMALL) {
        uint n = min(counters.small_count, frame.raster_capacity);
        counters.args_small = fold((n + WG_SIZE - 1u) / WG_SIZE);
    } else if (push.mode == INDIRECT_CLIP) {
        counters.args_clip = fold((counters.clip_count + WG_SIZE - 1u) / WG_SIZE);
    } else if (push.mode == INDIRECT_SHADE) {
        counters.args_shade = fold(counters.tiles_nonempty);
    } else {
        // An overflowing bin buffer is not scattered (the host grows it and re-runs).
        uint n = counters.bin_total <= frame.bin_capacity ? counters.bin_total : 0u;
        counters.args_fill = fold((n + WG_SIZE - 1u) / WG_SIZE);
    }
}
