#version 450
// shade stage: one workgroup per non-empty tile, one invocation per pixel, shading each visible
// pixel exactly once.  Empty tiles cost nothing: the host clears the image to the background.
// Consumes: tile_list[] (from binning), depth_id[] (from fill), interp[] (from setup), world[]
// (from vertex), indices, materials, lights.  Produces: color[] (RGBA8, packUnorm4x8).
// The material's model picks where the equation (lighting.glsl) is evaluated.
#extension GL_KHR_shader_subgroup_arithmetic : require
#include "common.glsl"
#include "lighting.glsl"
layout(local_size_x = TILE_SIZE, local_size_y = TILE_SIZE) in;

void shade_pixel(uvec2 px);

void main() {
    uint tile = tile_list[linear_group()];
    // px: the pixel in the image; buffers hold the current band only.
    uvec2 px = uvec2(tile % frame.tiles_x, tile / frame.tiles_x) * TILE_SIZE + gl_LocalInvocationID.xy;
    px.y += frame.band_y0;
    bool covered = px.x < frame.width && px.y < frame.band_y0 + frame.band_rows &&
        uint(depth_id[(px.y - frame.band_y0) * frame.width + px.x] & 0xFFFFFFFFul) != NO_TRIANGLE;
    // One atomic per subgroup: every lane takes part (no early return before this).
    uint shaded = subgroupAdd(covered ? 1u : 0u);
    if (subgroupElect() && shaded > 0u) atomicAdd(counters.pixels_shaded, shaded);
    if (covered) shade_pixel(px);
}

// Shades the covered pixel px.
void shade_pixel(uvec2 px) {
    uint idx = (px.y - frame.band_y0) * frame.width + px.x;
    uint t = uint(depth_id[idx] & 0xFFFFFFFFul);
    // Members are read one by one, only those used: on lavapipe every load is paid per lane,
    // and they, not the arithmetic, dominate this stage.
    vec3 d = vec3(vec2(px) + 0.5 - interp[t].origin.xy, 1.0);
    // b_i / w at this pixel; normalising gives the perspective-correct barycentrics.
    vec3 l = vec3(dot(interp[t].l0.xyz, d), dot(interp[t].l1.xyz, d), dot(interp[t].l2.xyz, d));
    vec3 b = l / (l.x + l.y + l.z);

    uint i0 = indices[3u * t], i1 = indices[3u * t + 1u], i2 = indices[3u * t + 2u];
    uint mi = interp[t].material;
    uint shading = materials[mi].mode.x;
    float side = (interp[t].flags & INTERP_BACK) != 0u ? -1.0 : 1.0;  // back face, two-sided
    vec3 I;
    if (shading == SHADING_GOURAUD) {
        vec3 c0 = side > 0.0 ? world[i0].color_front.rgb : world[i0].color_back.rgb;
        vec3 c1 = side > 0.0 ? world[i1].color_front.rgb : world[i1].color_back.rgb;
        vec3 c2 = side > 0.0 ? world[i2].color_front.rgb : world[i2].color_back.rgb;
        I = b.x * c0 + b.y * c1 + b.z * c2;
    } else if (shading == SHADING_FLAT) {
        I = interp[t].flat_color.rgb;  // one colour per triangle, from setup
    } else {
        // Phong and toon: interpolated position and normal, the equation at the pixel.
        vec3 p0 = world[i0].position.xyz, p1 = world[i1].position.xyz, p2 = world[i2].position.xyz;
        vec3 P = b.x * p0 + b.y * p1 + b.z * p2;
        vec3 N = b.x * world[i0].normal.xyz + b.y * world[i1].normal.xyz + b.z * world[i2].normal.xyz;
        float len = length(N);
        if (!(len > 1e-12)) {
            // Opposite vertex normals cancelled: fall back to the geometric normal.
            N = cross(p1 - p0, p2 - p0);
            len = length(N);
        }
        I = illuminate(materials[mi], P, len > 0.0 ? side * N / len : vec3(0.0));
    }
    color[idx] = packUnorm4x8(vec4(clamp(I, 0.0, 1.0), 1.0));
}
