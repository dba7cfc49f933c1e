#version 450
// shade stage: one workgroup per non-empty tile, one invocation per pixel, shading each visible
// pixel exactly once.  Empty tiles cost nothing: the host clears the image to the background.
// Consumes: tile_list[] (from binning), depth_id[] (from fill), interp[] (from setup), world[]
// (from vertex), indices, materials, lights.  Produces: color[] (RGBA8, packUnorm4x8).
// I = I_a k_a + sum_i f_att,i I_p,i [k_d (N.L_i) + k_s (R_i.V)^n], per channel, clamped.
#include "common.glsl"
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
    vec3 P = b.x * v0.position.xyz + b.y * v1.position.xyz + b.z * v2.position.xyz;
    vec3 N = b.x * v0.normal.xyz + b.y * v1.normal.xyz + b.z * v2.normal.xyz;
    float len = length(N);
    if (!(len > 1e-12)) {
        // Opposite vertex normals cancelled: fall back to the geometric normal.
        N = cross(v1.position.xyz - v0.position.xyz, v2.position.xyz - v0.position.xyz);
        len = length(N);
    }
    N = N / len;
    if ((ti.flags & INTERP_BACK) != 0u) N = -N;  // back face of a two-sided material

    MaterialGpu m = materials[ti.material];
    vec3 V = normalize(frame.eye.xyz - P);
    vec3 I = frame.ambient.rgb * m.ka.rgb;
    float n = m.ks.w;
    for (uint k = 0u; k < frame.light_count; ++k) {
        LightGpu light = lights[k];
        vec3 Lv = light.position.xyz - P;
        float dist = length(Lv);
        if (!(dist > 0.0)) continue;  // light on the surface: no direction
        vec3 L = Lv / dist;
        float ndl = dot(N, L);
        if (ndl <= 0.0) continue;
        vec3 R = 2.0 * ndl * N - L;
        float rv = max(dot(R, V), 0.0);
        float spec = n == 0.0 ? 1.0 : pow(rv, n);
        vec3 att = light.attenuation.xyz;
        float f_att = 1.0 / (att.x + att.y * dist + att.z * dist * dist);
        I += f_att * light.intensity.rgb * (m.kd.rgb * ndl + m.ks.rgb * spec);
    }
    color[idx] = packUnorm4x8(vec4(clamp(I, 0.0, 1.0), 1.0));
}
