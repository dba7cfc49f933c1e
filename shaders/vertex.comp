#version 450
// vertex stage.
// Consumes: vertices (object space, stored once per mesh), objects (matrices).
// Produces: clip[] (clip-space position per vertex, for setup) and world[] (world-space position
// and normal per vertex, for shade; for Gouraud materials also the vertex's colour, both sides).
#include "common.glsl"
#include "lighting.glsl"
#include "texture.glsl"
layout(local_size_x = WG_SIZE) in;

void main() {
    load_addresses();
    uint k = linear_group() * WG_SIZE + gl_LocalInvocationID.x;
    if (k >= push.count) return;
    // A segment of the scene (see StagePush): stored vertex push.source + k goes to the
    // chunk's slot push.first + k, transformed by the segment's object.
    uint i = push.first + k;
    VertexIn v = vertices[push.source + k];
    uint object = push.object == OBJECT_OF_VERTEX ? v.object : push.object;
    mat4 m = objects[object].mvp;
    // Written out in the order of the rasterization contract (src/raster.rs, step 1) and
    // `precise`, so no multiply-add is fused: the CPU reference computes the same bits, and
    // coverage, decided by these values alone, matches exactly.
    precise float cx = ((m[0][0] * v.px + m[1][0] * v.py) + m[2][0] * v.pz) + m[3][0];
    precise float cy = ((m[0][1] * v.px + m[1][1] * v.py) + m[2][1] * v.pz) + m[3][1];
    precise float cz = ((m[0][2] * v.px + m[1][2] * v.py) + m[2][2] * v.pz) + m[3][2];
    precise float cw = ((m[0][3] * v.px + m[1][3] * v.py) + m[2][3] * v.pz) + m[3][3];
    clip[i] = vec4(cx, cy, cz, cw);

    // Members one by one: each load costs per lane on lavapipe, and the mvp is already read.
    vec4 wp = objects[object].model * vec4(v.px, v.py, v.pz, 1.0);
    mat3 nm = mat3(objects[object].normal0.xyz, objects[object].normal1.xyz, objects[object].normal2.xyz);
    vec3 wn = nm * vec3(v.nx, v.ny, v.nz);
    // The texture coordinates ride in the w of position and normal, so that shade reads them
    // with the vertex (it cannot index the stored uvs[]: world[] holds per-instance slots).
    vec2 uv = vec2(0.0);
    if (HAS_TEXTURES) {
        load_texture_addresses();
        uv = uvs[push.source + k];
    }
    world[i].position = vec4(wp.xyz, uv.x);
    world[i].normal = vec4(wn, uv.y);
    uint material = objects[object].material;
    if (HAS_GOURAUD && materials[material].mode.x == SHADING_GOURAUD) {
        MaterialGpu mat = materials[material];
        // Scene validation guarantees unit object normals and an invertible transform.
        vec3 n = normalize(wn);
        world[i].color_front = vec4(illuminate(mat, wp.xyz, n), 1.0);
        world[i].color_back = vec4(illuminate(mat, wp.xyz, -n), 1.0);
    }
}
