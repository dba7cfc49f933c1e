#version 450
// vertex stage.
// Consumes: vertices (object space, stored once per mesh), objects (matrices).
// Produces: clip[] (clip-space position per vertex, for setup) and world[] (world-space position
// and normal per vertex, for shade; for Gouraud materials also the vertex's colour, both sides).
#include "common.glsl"
#include "lighting.glsl"
#include "texture.glsl"
#include "wide.glsl"
layout(local_size_x = WG_SIZE) in;

// Object `object`'s matrices in six loads (wide.glsl): lavapipe pays per load instruction,
// whatever its width.  The bits are the std430 structs'.
void object_matrices(uint object, out mat4 m, out mat4 model, out mat3 nm) {
    u64vec4 m01 = objects_wide[object].mvp01, m23 = objects_wide[object].mvp23;
    m = mat4(as_vec4(m01.xy), as_vec4(m01.zw), as_vec4(m23.xy), as_vec4(m23.zw));
    u64vec4 w01 = objects_wide[object].model01, w23 = objects_wide[object].model23;
    model = mat4(as_vec4(w01.xy), as_vec4(w01.zw), as_vec4(w23.xy), as_vec4(w23.zw));
    u64vec4 n01 = objects_wide[object].normal01, n2 = objects_wide[object].normal2_material;
    nm = mat3(as_vec4(n01.xy).xyz, as_vec4(n01.zw).xyz, as_vec4(n2.xy).xyz);
}

void main() {
    load_addresses();
    // The object's matrices.  With one object in the scene they are uniforms (OBJECTS_VARY
    // off).  With many, a segment of one object (push.object) has them loaded here, before
    // any branch, at an index from push constants alone: lavapipe then loads them once per
    // subgroup, where a load in control flow or at a per-lane index is a loop over the lanes
    // (6 such loads made the vertex stage 4x slower with 64 objects).  A segment of many
    // small objects (OBJECT_OF_VERTEX) loads each vertex's own below.
    mat4 m, model;
    mat3 nm;
    if (!OBJECTS_VARY) {
        m = frame.object_mvp;
        model = frame.object_model;
        nm = mat3(frame.object_normal0.xyz, frame.object_normal1.xyz, frame.object_normal2.xyz);
    } else {
        object_matrices(push.object == OBJECT_OF_VERTEX ? 0u : push.object, m, model, nm);
    }
    uint k = linear_group() * WG_SIZE + gl_LocalInvocationID.x;
    if (k >= push.count) return;
    // A segment of the scene (see StagePush): stored vertex push.source + k goes to the
    // chunk's slot push.first + k, transformed by the segment's object.
    uint i = push.first + k;
    // The vertex in one load (wide.glsl).
    u64vec4 vw = vertices_wide[push.source + k];
    VertexIn v;
    v.px = as_vec4(vw.xy).x;
    v.py = as_vec4(vw.xy).y;
    v.pz = as_vec4(vw.xy).z;
    v.object = as_uvec4(vw.xy).w;
    v.nx = as_vec4(vw.zw).x;
    v.ny = as_vec4(vw.zw).y;
    v.nz = as_vec4(vw.zw).z;
    uint object = push.object == OBJECT_OF_VERTEX ? v.object : push.object;
    if (OBJECTS_VARY && push.object == OBJECT_OF_VERTEX) object_matrices(object, m, model, nm);
    // Written out in the order of the rasterization contract (src/raster.rs, step 1) and
    // `precise`, so no multiply-add is fused: the CPU reference computes the same bits, and
    // coverage, decided by these values alone, matches exactly.
    precise float cx = ((m[0][0] * v.px + m[1][0] * v.py) + m[2][0] * v.pz) + m[3][0];
    precise float cy = ((m[0][1] * v.px + m[1][1] * v.py) + m[2][1] * v.pz) + m[3][1];
    precise float cz = ((m[0][2] * v.px + m[1][2] * v.py) + m[2][2] * v.pz) + m[3][2];
    precise float cw = ((m[0][3] * v.px + m[1][3] * v.py) + m[2][3] * v.pz) + m[3][3];
    clip[i] = vec4(cx, cy, cz, cw);

    vec4 wp = model * vec4(v.px, v.py, v.pz, 1.0);
    vec3 wn = nm * vec3(v.nx, v.ny, v.nz);
    // The texture coordinates ride in the w of position and normal, so that shade reads them
    // with the vertex (it cannot index the stored uvs[]: world[] holds per-instance slots).
    vec2 uv = vec2(0.0);
    if (HAS_TEXTURES) {
        load_texture_addresses();
        uv = uvs[push.source + k];
    }
    // Position and normal in one store (VertexOut's first 32 bytes).
    world_wide[WORLD_WORDS * i] = u64vec4(as_words(vec4(wp.xyz, uv.x)), as_words(vec4(wn, uv.y)));
    if (!HAS_GOURAUD) return;
    uint material = objects[object].material;
    if (materials[material].mode.x == SHADING_GOURAUD) {
        MaterialGpu mat = materials[material];
        // Scene validation guarantees unit object normals and an invertible transform.
        vec3 n = normalize(wn);
        gouraud[i].front = vec4(illuminate(mat, wp.xyz, n), 1.0);
        gouraud[i].back = vec4(illuminate(mat, wp.xyz, -n), 1.0);
    }
}
