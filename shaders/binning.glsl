// Shared by the two binning passes.  mode BINNING_COUNT counts entries per tile into
// tile_count; after binning_scan has turned tile_count into each tile's first slot, mode
// BINNING_SCATTER writes the entries, so every bin is sized exactly and nothing is dropped.

void bin_emit(uint r, uint tile) {
    uint slot = atomicAdd(tile_count[tile], 1u);
    if (push.mode == BINNING_SCATTER) bins[slot] = uvec2(r, tile);
}

// The scatter pass does nothing when the bins would overflow: the host grows the buffer to
// counters.bin_total and renders again.
bool scatter_overflows() {
    return push.mode == BINNING_SCATTER && counters.bin_total > frame.bin_capacity;
}
