// Wide views of the buffers that the stages read per lane.  lavapipe runs every storage-buffer
// load instruction as a loop over the subgroup's lanes with a bounds check per component,
// whatever the load's width, so a stage pays per load instruction, not per byte: these views
// read the same buffers as 64-bit words, up to 32 bytes a load, in the scalar layout, so that a
// struct's members need no 32-byte alignment.  The bits are those of the std430 structs
// (src/abi_defs.rs; their sizes are checked by a test in src/gpu/shaders.rs), so the values
// are the same.  Included after common.glsl.
#extension GL_EXT_scalar_block_layout : require

// TriInterp (128 bytes): origin | depth, l0 | l1, l2 | flat_color, (material, flags, v0, v1,
// v2, pads).
struct InterpWide {
    u64vec4 origin_depth;
    u64vec4 l0_l1;
    u64vec4 l2_flat;
    u64vec4 tail;
};
// RasterTri (48 bytes): the six vertex coordinates, tri and flags | bbox.
struct RasterWide {
    u64vec4 coords_tri_flags;
    u64vec2 bbox;
};
// ObjectGpu (192 bytes): the mvp's columns 0 | 1, 2 | 3, the model's likewise, normal0 |
// normal1, normal2 | (material, flags, pads).
struct ObjectWide {
    u64vec4 mvp01;
    u64vec4 mvp23;
    u64vec4 model01;
    u64vec4 model23;
    u64vec4 normal01;
    u64vec4 normal2_material;
};
// MaterialGpu (64 bytes): ka | kd, ks | mode.
struct MaterialWide {
    u64vec4 ka_kd;
    u64vec4 ks_mode;
};
#ifdef ADDRESSES
layout(buffer_reference, scalar, buffer_reference_align = 8) buffer InterpWideRef { InterpWide v[]; };
layout(buffer_reference, scalar, buffer_reference_align = 8) buffer WorldWideRef { u64vec4 v[]; };
layout(buffer_reference, scalar, buffer_reference_align = 8) readonly buffer VerticesWideRef { u64vec4 v[]; };
layout(buffer_reference, scalar, buffer_reference_align = 8) buffer RasterWideRef { RasterWide v[]; };
layout(buffer_reference, scalar, buffer_reference_align = 4) readonly buffer IndicesWideRef { uvec3 v[]; };
#define interp_wide (InterpWideRef(frame.addr_interp).v)
#define world_wide (WorldWideRef(frame.addr_world).v)
#define vertices_wide (VerticesWideRef(frame.addr_vertices).v)
#define raster_wide (RasterWideRef(frame.addr_raster).v)
#define tri_indices (IndicesWideRef(frame.addr_indices).v)
#else
layout(scalar, set = 0, binding = BIND_INTERP) buffer InterpWideBlock { InterpWide interp_wide[]; };
layout(scalar, set = 0, binding = BIND_WORLD) buffer WorldWideBlock { u64vec4 world_wide[]; };
// VertexIn (32 bytes): position | object, normal | pad.
layout(scalar, set = 0, binding = BIND_VERTICES) readonly buffer VerticesWideBlock { u64vec4 vertices_wide[]; };
layout(scalar, set = 0, binding = BIND_RASTER) buffer RasterWideBlock { RasterWide raster_wide[]; };
// Input triangles: three indices each.
layout(scalar, set = 0, binding = BIND_INDICES) readonly buffer IndicesWideBlock { uvec3 tri_indices[]; };
#endif
// depth_id[] (common.glsl) two or four samples at a time: a pixel's samples are contiguous.
layout(scalar, set = 0, binding = BIND_DEPTH) buffer DepthPairBlock { u64vec2 depth_pair[]; };
layout(scalar, set = 0, binding = BIND_DEPTH) buffer DepthWideBlock { u64vec4 depth_wide[]; };
layout(scalar, set = 0, binding = BIND_MATERIALS) readonly buffer MaterialsWideBlock { MaterialWide materials_wide[]; };
layout(scalar, set = 0, binding = BIND_OBJECTS) readonly buffer ObjectsWideBlock { ObjectWide objects_wide[]; };
// VertexOut is 64 bytes: two 32-byte words, position | normal first.
const uint WORLD_WORDS = 2u;

// The 32-bit words of w as floats and as unsigned integers, and back.
vec4 as_vec4(u64vec2 w) {
    return vec4(uintBitsToFloat(unpackUint2x32(w.x)), uintBitsToFloat(unpackUint2x32(w.y)));
}
uvec4 as_uvec4(u64vec2 w) {
    return uvec4(unpackUint2x32(w.x), unpackUint2x32(w.y));
}
u64vec2 as_words(vec4 v) {
    uvec4 u = floatBitsToUint(v);
    return u64vec2(packUint2x32(u.xy), packUint2x32(u.zw));
}
u64vec2 as_words(uvec4 u) {
    return u64vec2(packUint2x32(u.xy), packUint2x32(u.zw));
}

// Raster triangle r, in two loads instead of one per member.
RasterTri load_raster(uint r) {
    u64vec4 a = raster_wide[r].coords_tri_flags;
    uvec4 b = as_uvec4(a.zw);
    ivec4 xy = ivec4(as_uvec4(a.xy));
    ivec4 bbox = ivec4(as_uvec4(raster_wide[r].bbox));
    return RasterTri(xy.x, xy.y, xy.z, xy.w, int(b.x), int(b.y), b.z, b.w, bbox);
}
