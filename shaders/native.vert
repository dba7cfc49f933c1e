#version 450
// native pipeline, vertex shader: lavapipe's own rasterizer draws the scene that the compute
// stages draw, as the coverage oracle and the speed baseline (src/gpu/native.rs).
// Consumes: the vertex buffer (VertexIn: object-space position at offset 0, normal at 16),
// objects[] (matrices), the object index in the push constant (one draw per object).
// Produces: gl_Position, and the world-space position and normal for the fragment shader.
// FrameUniforms holds 64-bit buffer addresses (unused here).
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#include "abi.glsl"

// Bindings: the NATIVE_BIND_* constants of src/abi_defs.rs.
layout(std430, set = 0, binding = NATIVE_BIND_OBJECTS) readonly buffer ObjectsBlock { ObjectGpu objects[]; };
layout(push_constant) uniform PushBlock { NativePush pc; };

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 0) out vec3 world_position;
layout(location = 1) out vec3 world_normal;

void main() {
    ObjectGpu o = objects[pc.object];
    mat4 m = o.mvp;
    vec3 v = in_position;
    // The clip position exactly as vertex.comp computes it (src/raster.rs, step 1: this order,
    // no fused multiply-add), so both rasterizers start from the same bits.
    precise float cx = ((m[0][0] * v.x + m[1][0] * v.y) + m[2][0] * v.z) + m[3][0];
    precise float cy = ((m[0][1] * v.x + m[1][1] * v.y) + m[2][1] * v.z) + m[3][1];
    precise float cz = ((m[0][2] * v.x + m[1][2] * v.y) + m[2][2] * v.z) + m[3][2];
    precise float cw = ((m[0][3] * v.x + m[1][3] * v.y) + m[2][3] * v.z) + m[3][3];
    gl_Position = vec4(cx, cy, cz, cw);
    world_position = (o.model * vec4(v, 1.0)).xyz;
    world_normal = mat3(o.normal0.xyz, o.normal1.xyz, o.normal2.xyz) * in_normal;
}
