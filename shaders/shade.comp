#version 450
// shade stage: one workgroup per non-empty tile, one invocation per pixel, shading each visible
// pixel exactly once.  Empty tiles cost nothing: the host clears the image to the background.
// Consumes: tile_list[] (from binning), depth_id[] (from fill), interp[] (from setup), world[]
// (from vertex), indices, materials, lights.  Produces: color[] (RGBA8, packUnorm4x8).
// The material's model picks where the equation (lighting.glsl) is evaluated.
#include "common.glsl"
#include "lighting.glsl"
layout(local_size_x = TILE_SIZE, local_size_y = TILE_SIZE) in;

void main() {
    uint tile = tile_list[linear_group()];
    uvec2 px = uvec2(tile % frame.tiles_x, tile / frame.tiles_x) * TILE_SIZE + gl_LocalInvocationID.xy;
    if (px.x >= frame.width || px.y >= frame.height) return;
    uint idx = px.y * frame.width + px.x;
    uint t = uint(depth_id[idx] & 0xFFFFFFFFul);
    if (t == NO_TRIANGLE) return;  // background, already cleared
    TriInterp ti = interp[t];
    vec3 d = vec3(vec2(px) + 0.5 - ti.origin.xy, 1.0);
    // b_i / w at this pixel; normalising gives the perspective-correct barycentrics.
    vec3 l = vec3(dot(ti.l0.xyz, d), dot(ti.l1.xyz, d), dot(ti.l2.xyz, d));
    vec3 b = l / (l.x + l.y + l.z);

    uint i0 = indices[3u * t], i1 = indices[3u * t + 1u], i2 = indices[3u * t + 2u];
    VertexOut v0 = world[i0], v1 = world[i1], v2 = world[i2];
    MaterialGpu m = materials[ti.material];
    float side = (ti.flags & INTERP_BACK) != 0u ? -1.0 : 1.0;  // back face of a two-sided material
    vec3 I;
    if (m.mode.x == SHADING_GOURAUD) {
        vec4 c0 = side > 0.0 ? v0.color_front : v0.color_back;
        vec4 c1 = side > 0.0 ? v1.color_front : v1.color_back;
        vec4 c2 = side > 0.0 ? v2.color_front : v2.color_back;
        I = b.x * c0.rgb + b.y * c1.rgb + b.z * c2.rgb;
    } else if (m.mode.x == SHADING_FLAT) {
        // One colour per triangle: its centroid and its face normal (counter-clockwise front).
        vec3 P = (v0.position.xyz + v1.position.xyz + v2.position.xyz) / 3.0;
        vec3 N = cross(v1.position.xyz - v0.position.xyz, v2.position.xyz - v0.position.xyz);
        float len = length(N);
        I = illuminate(m, P, len > 0.0 ? side * N / len : vec3(0.0));
    } else {
        vec3 P = b.x * v0.position.xyz + b.y * v1.position.xyz + b.z * v2.position.xyz;
        vec3 N = b.x * v0.normal.xyz + b.y * v1.normal.xyz + b.z * v2.normal.xyz;
        float len = length(N);
        if (!(len > 1e-12)) {
            // Opposite vertex normals cancelled: fall back to the geometric normal.
            N = cross(v1.position.xyz - v0.position.xyz, v2.position.xyz - v0.position.xyz);
            len = length(N);
        }
        I = illuminate(m, P, len > 0.0 ? side * N / len : vec3(0.0));
    }
    color[idx] = packUnorm4x8(vec4(clamp(I, 0.0, 1.0), 1.0));
}
