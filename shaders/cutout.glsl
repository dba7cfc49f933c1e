// Cut-outs (src/raster.rs, step 6): whether a covered sample of a RASTER_CUTOUT triangle is
// kept.  Included by fill.comp after common.glsl, wide.glsl, texture.glsl and barycentric.glsl.
// Per triangle the test reads its entry in tris[], its material's threshold
// (MATERIAL_ALPHA_SHIFT) and, with an alpha map, its vertices' clip positions and texture
// coordinates; per sample one texel.  Scenes without cut-outs compile it out (ALPHA_TEST), and in those
// with, only RASTER_CUTOUT triangles run it.

layout(constant_id = SPEC_ALPHA_TEST) const bool ALPHA_TEST = true;
layout(constant_id = SPEC_MATERIALS_VARY) const bool MATERIALS_VARY = true;

// Texture coordinates of world[] slot i (the vertex stage puts them in the w of position and
// normal).
vec2 world_uv(uint i) {
    u64vec4 w = world_wide[WORLD_WORDS * i];
    return vec2(as_vec4(w.xy).w, as_vec4(w.zw).w);
}

// What the alpha test of one triangle reads, loaded once per fill invocation (per bin entry or
// small triangle), not per sample: lavapipe pays every load per lane.
struct CutoutTri {
    uint threshold;  // MATERIAL_ALPHA_SHIFT's
    bool mapped;     // the alpha map applies (else the texel alpha is 255)
    vec4 c0, c1, c2; // clip positions
    vec2 t0, t1, t2; // texture coordinates
    vec4 transform;  // the map's uv * xy + uv.yx * cross + zw
    vec2 cross;
    MapTex tex;
    uint offset;     // level 0's first texel
};

// The alpha test's data of input triangle `tri`, whose material is a cut-out.
CutoutTri cutout_tri(uint tri) {
    CutoutTri c;
    uvec4 entry = as_uvec4(tris_wide[tri - push.triangle_base].slots_info);
    uint mi = entry.w >> TRI_MATERIAL_SHIFT;
    uvec4 mode = MATERIALS_VARY ? as_uvec4(materials_wide[mi].ks_mode.zw) : frame.material_mode;
    c.threshold = mode.y >> MATERIAL_ALPHA_SHIFT;
    c.mapped = HAS_TEXTURES && (mode.w & (1u << MAP_ALPHA)) != 0u;
    if (c.mapped) {
        load_texture_addresses();
        c.c0 = clip[entry.x];
        c.c1 = clip[entry.y];
        c.c2 = clip[entry.z];
        c.t0 = world_uv(entry.x);
        c.t1 = world_uv(entry.y);
        c.t2 = world_uv(entry.z);
        uint slot = mi * MAP_KINDS + MAP_ALPHA;
        c.transform = maps[slot].transform;
        c.cross = vec2(maps[slot].cross_u, maps[slot].cross_v);
        c.tex = map_tex(slot);
        c.offset = tex_levels[c.tex.first].offset;
    }
    return c;
}

// Whether the sample at image point `at` (pixels from the top-left corner) of the triangle of
// `c` passes its alpha test: the level-0 texel whose square contains the sample's transformed
// texture coordinates (the nearest texel) has at least the threshold's alpha.
bool cutout_keeps(CutoutTri c, vec2 at) {
    if (!c.mapped) return 255u >= c.threshold;
    vec3 l;
    vec2 g0, g1, g2;
    barycentric_planes(c.c0, c.c1, c.c2, at, l, g0, g1, g2);
    float S = l.x + l.y + l.z;
    vec3 b = S != 0.0 ? l / S : vec3(1.0 / 3.0);
    vec2 uv = b.x * c.t0 + b.y * c.t1 + b.z * c.t2;
    vec2 st = transform_along(c.transform, c.cross, uv) + c.transform.zw;
    return (texels[c.offset + uint(nearest_texel(c.tex.size, c.tex.wrap, st))] >> 24) >= c.threshold;
}
