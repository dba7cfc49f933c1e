#version 450
// Helper of the shadow passes: turns a shadow view's visibility into its map, on the device.
// Consumes: depth_id[] of the band just filled (from fill, one sample per texel).
// Produces: shadow_maps[push.first + i] = the nearest depth z/w of texel i of the band, or
// infinity where no triangle covers it: what shade's lookup (shadow.glsl) compares against.
// push.count is the band's texel count.
#include "common.glsl"
layout(local_size_x = WG_SIZE) in;
layout(std430, set = 0, binding = BIND_SHADOW_MAPS) writeonly buffer ShadowMapsBlock { float shadow_maps[]; };

void main() {
    uint i = linear_group() * WG_SIZE + gl_LocalInvocationID.x;
    if (i >= push.count) return;
    uint64_t key = depth_id[i];
    // The key is (depth bits << 32 | triangle id); NO_TRIANGLE: nothing drawn.
    shadow_maps[push.first + i] = uint(key) == NO_TRIANGLE
        ? uintBitsToFloat(0x7F800000u)
        : uintBitsToFloat(uint(key >> 32));
}
