// native pipeline, fragment shader body, included by native.frag (colour only: the timed
// baseline, what a user's pipeline writes) and native_ids.frag (NATIVE_IDS: also the triangle
// id, for the untimed coverage comparison).
// The Phong model of shade.comp (normals interpolated perspective-correctly, the equation of
// lighting.glsl per pixel in world space).
// Consumes: the interpolated world position and normal, frame (eye, ambient, light count),
// objects[] (material), materials[], lights[], the push constant of native.vert.
// Produces: colour (RGBA8 UNORM attachment) and, with NATIVE_IDS, the triangle id (R32_UINT
// attachment), so that coverage and visibility can be compared pixel by pixel with the
// compute path.
// FrameUniforms holds 64-bit buffer addresses (unused here).
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#include "abi.glsl"

// Bindings: the NATIVE_BIND_* constants of src/abi_defs.rs.
layout(std140, set = 0, binding = NATIVE_BIND_FRAME) uniform FrameBlock { FrameUniforms frame; };
layout(std430, set = 0, binding = NATIVE_BIND_OBJECTS) readonly buffer ObjectsBlock { ObjectGpu objects[]; };
layout(std430, set = 0, binding = NATIVE_BIND_MATERIALS) readonly buffer MaterialsBlock { MaterialGpu materials[]; };
layout(std430, set = 0, binding = NATIVE_BIND_LIGHTS) readonly buffer LightsBlock { LightGpu lights[]; };
#define LIGHT(k, m) lights[k].m
// The native baseline draws no shadows (lighting.glsl leaves out shadow.glsl).
#define LIGHTING_NO_SHADOWS
layout(push_constant) uniform PushBlock { NativePush pc; };

#include "lighting.glsl"

layout(location = 0) in vec3 world_position;
layout(location = 1) in vec3 world_normal;
layout(location = 0) out vec4 out_color;
#ifdef NATIVE_IDS
layout(location = 1) out uint out_triangle;
#endif

void main() {
    vec3 P = world_position;
    // The geometric normal, should the interpolated one vanish (opposite vertex normals): from
    // the screen-space derivatives of P, so it is taken in uniform control flow.  Turned to
    // face the eye, it is what shade.comp's winding normal is after its back-face flip.
    vec3 G = cross(dFdx(P), dFdy(P));
    vec3 N = world_normal;
    float len = length(N);
    if (len > 1e-12) {
        N = N / len;
        // Back face of a two-sided material (one-sided ones are culled by the pipeline).
        if (!gl_FrontFacing) N = -N;
    } else {
        float g = length(G);
        N = g > 0.0 ? G / g : vec3(0.0);
        if (dot(N, frame.eye.xyz - P * frame.eye.w) < 0.0) N = -N;
    }
    MaterialGpu m = materials[objects[pc.object].material];
    out_color = vec4(illuminate(m, P, N), 1.0);
#ifdef NATIVE_IDS
    // Vulkan numbers the primitives of each draw from 0; one draw per object.
    out_triangle = uint(gl_PrimitiveID) + pc.first_triangle;
#endif
}
