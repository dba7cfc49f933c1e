// Shared by every stage: the generated ABI (structs and constants from src/abi_defs.rs), the
// buffer bindings and small helpers.  Each stage uses only the bindings it needs.
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require
#ifdef ADDRESSES
#extension GL_EXT_buffer_reference : require
#endif
#include "abi.glsl"

layout(std140, set = 0, binding = BIND_FRAME) uniform FrameBlock { FrameUniforms frame; };
layout(std430, set = 0, binding = BIND_OBJECTS) readonly buffer ObjectsBlock { ObjectGpu objects[]; };
layout(std430, set = 0, binding = BIND_MATERIALS) readonly buffer MaterialsBlock { MaterialGpu materials[]; };
layout(std430, set = 0, binding = BIND_LIGHTS) readonly buffer LightsBlock { LightGpu lights[]; };
layout(std140, set = 0, binding = BIND_LIGHTS_UBO) uniform LightsUbo { LightGpu ubo_lights[MAX_UBO_LIGHTS]; };
// Member m of light k, from the buffer the stage is specialised to (LIGHTS_SSBO, lighting.glsl).
#define LIGHT(k, m) (LIGHTS_SSBO ? lights[k].m : ubo_lights[k].m)
layout(std430, set = 0, binding = BIND_COUNTERS) buffer CountersBlock { Counters counters; };
layout(std430, set = 0, binding = BIND_TILE_COUNT) buffer TileCountBlock { uint tile_count[]; };
layout(std430, set = 0, binding = BIND_TILE_LIST) buffer TileListBlock { uint tile_list[]; };
layout(std430, set = 0, binding = BIND_DEPTH) buffer DepthBlock { uint64_t depth_id[]; };
layout(std430, set = 0, binding = BIND_COLOR) buffer ColorBlock { uint color[]; };

// The buffers whose size grows with the scene.  build.rs compiles every stage twice: with
// ADDRESSES (x.addr.spv) they are reached by device address (FrameUniforms.addr_*), so that no
// binding's range limits a scene (maxStorageBufferRange: 128 MiB on lavapipe, 2 M raster
// triangles), only the allocation; the renderer uses that variant only for scenes
// that need it.  Each name reads like the array it replaces.
#ifdef ADDRESSES
// One buffer reached by address: its reference type NAME_t and this invocation's NAME_ref.
#define BUFFER_REF(QUAL, ELEM, ALIGN, NAME) \
    layout(buffer_reference, std430, buffer_reference_align = ALIGN) QUAL buffer NAME##_t { ELEM v[]; }; \
    NAME##_t NAME##_ref
BUFFER_REF(readonly, VertexIn, 16, vertices);
#define vertices (vertices_ref.v)
BUFFER_REF(readonly, uint, 4, indices);
#define indices (indices_ref.v)
BUFFER_REF(, vec4, 16, clip);
#define clip (clip_ref.v)
BUFFER_REF(, VertexOut, 16, world);
#define world (world_ref.v)
BUFFER_REF(, GouraudColors, 16, gouraud);
#define gouraud (gouraud_ref.v)
BUFFER_REF(, RasterTri, 16, raster);
#define raster (raster_ref.v)
BUFFER_REF(, TriRecord, 16, tris);
#define tris (tris_ref.v)
BUFFER_REF(, uint, 4, clip_list);
#define clip_list (clip_list_ref.v)
BUFFER_REF(, uint, 4, large);
#define large (large_ref.v)
BUFFER_REF(, uvec2, 8, bins);
#define bins (bins_ref.v)
BUFFER_REF(readonly, uint, 4, edges);
#define edges (edges_ref.v)
BUFFER_REF(, uint, 4, small);
#define small (small_ref.v)

// Loads the buffer addresses once per invocation (every stage calls it first): read from the
// uniform buffer at each access, they cost lavapipe a load per array access.
void load_addresses() {
    vertices_ref = vertices_t(frame.addr_vertices);
    indices_ref = indices_t(frame.addr_indices);
    clip_ref = clip_t(frame.addr_clip);
    world_ref = world_t(frame.addr_world);
    gouraud_ref = gouraud_t(frame.addr_gouraud);
    raster_ref = raster_t(frame.addr_raster);
    tris_ref = tris_t(frame.addr_tris);
    clip_list_ref = clip_list_t(frame.addr_clip_list);
    large_ref = large_t(frame.addr_large);
    bins_ref = bins_t(frame.addr_bins);
    edges_ref = edges_t(frame.addr_edges);
    small_ref = small_t(frame.addr_small);
}
#else
// The same buffers through bindings: the variant for scenes whose buffers all fit one binding,
// which lavapipe reads about twice as fast as through addresses (measured in shade).
layout(std430, set = 0, binding = BIND_VERTICES) readonly buffer VerticesBlock { VertexIn vertices[]; };
layout(std430, set = 0, binding = BIND_INDICES) readonly buffer IndicesBlock { uint indices[]; };
layout(std430, set = 0, binding = BIND_CLIP) buffer ClipBlock { vec4 clip[]; };
layout(std430, set = 0, binding = BIND_WORLD) buffer WorldBlock { VertexOut world[]; };
layout(std430, set = 0, binding = BIND_GOURAUD) buffer GouraudBlock { GouraudColors gouraud[]; };
layout(std430, set = 0, binding = BIND_RASTER) buffer RasterBlock { RasterTri raster[]; };
layout(std430, set = 0, binding = BIND_TRIS) buffer TrisBlock { TriRecord tris[]; };
layout(std430, set = 0, binding = BIND_CLIP_LIST) buffer ClipListBlock { uint clip_list[]; };
layout(std430, set = 0, binding = BIND_LARGE) buffer LargeBlock { uint large[]; };
layout(std430, set = 0, binding = BIND_BINS) buffer BinsBlock { uvec2 bins[]; };
layout(std430, set = 0, binding = BIND_EDGES) readonly buffer EdgesBlock { uint edges[]; };
layout(std430, set = 0, binding = BIND_SMALL) buffer SmallBlock { uint small[]; };
void load_addresses() {}
#endif

// The push constant of every stage (StagePush): the pass of a multi-pass shader, and for vertex
// and setup the range of input vertices or triangles dispatched (the host dispatches each run of
// objects not culled whole, see Skips::mesh_frustum).
layout(push_constant) uniform PushBlock { StagePush push; };

// Index of this workgroup when a dispatch larger than MAX_GROUPS_X was folded into a second
// axis (see indirect.comp and the host's dispatch helper).
uint linear_group() {
    return gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x;
}

// Sample s's position in its pixel, in 1/SAMPLE_GRID px from the top-left corner
// (FrameUniforms.sample_positions: one byte a sample, x in the low nibble).
uvec2 sample_grid_position(uint s) {
    uint pos = (frame.sample_positions[s / 4u] >> (8u * (s % 4u))) & 0xFFu;
    return uvec2(pos & 15u, pos >> 4u);
}
