// Cut-outs (src/raster.rs, step 6): whether a covered sample of a RASTER_CUTOUT triangle is
// kept.  Included by fill.comp after common.glsl, wide.glsl, texture.glsl and barycentric.glsl.
// The test reads the triangle's entry in tris[], its material's threshold
// (MATERIAL_ALPHA_SHIFT) and, with an alpha map, its vertices' clip positions and texture
// coordinates and one texel: scenes without cut-outs compile it out (ALPHA_TEST), and in those
// with, only RASTER_CUTOUT triangles run it.

layout(constant_id = SPEC_ALPHA_TEST) const bool ALPHA_TEST = true;
layout(constant_id = SPEC_MATERIALS_VARY) const bool MATERIALS_VARY = true;

// Texture coordinates of world[] slot i (the vertex stage puts them in the w of position and
// normal).
vec2 world_uv(uint i) {
    u64vec4 w = world_wide[WORLD_WORDS * i];
    return vec2(as_vec4(w.xy).w, as_vec4(w.zw).w);
}

// The alpha (0..255) of the level-0 texel of map `slot` whose square contains the transformed
// uv (the nearest texel).
uint nearest_alpha(uint slot, vec2 uv) {
    MapTex t = map_tex(slot);
    vec4 tr = maps[slot].transform;
    vec2 st = wrap_uv(uv * tr.xy + tr.zw, t.wrap);
    int x = wrap_index(int(floor(st.x * float(t.size.x))), t.size.x, t.wrap.x);
    int y = wrap_index(int(floor((1.0 - st.y) * float(t.size.y))), t.size.y, t.wrap.y);
    return texels[tex_levels[t.first].offset + uint(y * t.size.x + x)] >> 24;
}

// Whether the sample at image point `at` (pixels from the top-left corner) of input triangle
// `tri`, whose material is a cut-out, passes its alpha test.
bool cutout_keeps(uint tri, vec2 at) {
    uvec4 entry = as_uvec4(tris_wide[tri - push.triangle_base].slots_info);
    uint mi = entry.w >> TRI_MATERIAL_SHIFT;
    uvec4 mode = MATERIALS_VARY ? as_uvec4(materials_wide[mi].ks_mode.zw) : frame.material_mode;
    uint threshold = mode.y >> MATERIAL_ALPHA_SHIFT;
    uint alpha = 255u;
    if (HAS_TEXTURES && (mode.w & (1u << MAP_ALPHA)) != 0u) {
        load_texture_addresses();
        vec3 l;
        vec2 g0, g1, g2;
        barycentric_planes(clip[entry.x], clip[entry.y], clip[entry.z], at, l, g0, g1, g2);
        float S = l.x + l.y + l.z;
        vec3 b = S != 0.0 ? l / S : vec3(1.0 / 3.0);
        vec2 uv = b.x * world_uv(entry.x) + b.y * world_uv(entry.y) + b.z * world_uv(entry.z);
        alpha = nearest_alpha(mi * MAP_KINDS + MAP_ALPHA, uv);
    }
    return alpha >= threshold;
}
