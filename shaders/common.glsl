// Shared by every stage: the generated ABI (structs and constants from src/abi_defs.rs), the
// buffer bindings and small helpers.  Each stage uses only the bindings it needs.
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require
#include "abi.glsl"

layout(std140, set = 0, binding = BIND_FRAME) uniform FrameBlock { FrameUniforms frame; };
layout(std430, set = 0, binding = BIND_VERTICES) readonly buffer VerticesBlock { VertexIn vertices[]; };
layout(std430, set = 0, binding = BIND_INDICES) readonly buffer IndicesBlock { uint indices[]; };
layout(std430, set = 0, binding = BIND_OBJECTS) readonly buffer ObjectsBlock { ObjectGpu objects[]; };
layout(std430, set = 0, binding = BIND_MATERIALS) readonly buffer MaterialsBlock { MaterialGpu materials[]; };
layout(std430, set = 0, binding = BIND_LIGHTS) readonly buffer LightsBlock { LightGpu lights[]; };
layout(std140, set = 0, binding = BIND_LIGHTS_UBO) uniform LightsUbo { LightGpu ubo_lights[MAX_UBO_LIGHTS]; };
// Member m of light k, from the buffer the stage is specialised to (LIGHTS_SSBO, lighting.glsl).
#define LIGHT(k, m) (LIGHTS_SSBO ? lights[k].m : ubo_lights[k].m)
layout(std430, set = 0, binding = BIND_CLIP) buffer ClipBlock { vec4 clip[]; };
layout(std430, set = 0, binding = BIND_WORLD) buffer WorldBlock { VertexOut world[]; };
layout(std430, set = 0, binding = BIND_RASTER) buffer RasterBlock { RasterTri raster[]; };
layout(std430, set = 0, binding = BIND_INTERP) buffer InterpBlock { TriInterp interp[]; };
layout(std430, set = 0, binding = BIND_COUNTERS) buffer CountersBlock { Counters counters; };
layout(std430, set = 0, binding = BIND_TILE_COUNT) buffer TileCountBlock { uint tile_count[]; };
layout(std430, set = 0, binding = BIND_TILE_LIST) buffer TileListBlock { uint tile_list[]; };
layout(std430, set = 0, binding = BIND_LARGE) buffer LargeBlock { uint large[]; };
layout(std430, set = 0, binding = BIND_BINS) buffer BinsBlock { uvec2 bins[]; };
layout(std430, set = 0, binding = BIND_DEPTH) buffer DepthBlock { uint64_t depth_id[]; };
layout(std430, set = 0, binding = BIND_COLOR) buffer ColorBlock { uint color[]; };
layout(std430, set = 0, binding = BIND_EDGES) readonly buffer EdgesBlock { uint edges[]; };
layout(std430, set = 0, binding = BIND_SMALL) buffer SmallBlock { uint small[]; };

// The push constant of every stage (StagePush): the pass of a multi-pass shader, and for vertex
// and setup the range of input vertices or triangles dispatched (the host dispatches each run of
// objects not culled whole, see Skips::mesh_frustum).
layout(push_constant) uniform PushBlock { StagePush push; };

// Index of this workgroup when a dispatch larger than MAX_GROUPS_X was folded into a second
// axis (see indirect.comp and the host's dispatch helper).
uint linear_group() {
    return gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x;
}
