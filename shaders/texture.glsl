// Texture maps, included by shade.comp after common.glsl and lighting.glsl: sampling with the
// frame's filter (FILTER_*) from texels[] (every texture and mip level packed, one
// packUnorm4x8 uint per texel; tex_levels[] says where each level starts), and the application
// of a material's maps (maps[], MAP_KINDS per material) at one pixel.  The reference sampler
// (src/reference/texture.rs) implements the same filters in f64 on the same pyramid.
//
// Conventions (docs/textures.md): texture coordinates are transformed by the map's
// -s / -o as uv * s + o; v = 0 is the bottom row of the image; a level of W x H texels has
// texel centres at ((i + 0.5) / W, 1 - (j + 0.5) / H).  Texel values are used as stored (no
// sRGB decoding), as k_d is.

// The scene has a textured material on a mesh with texture coordinates: without, everything
// here compiles out and shade reads no texture data.
layout(constant_id = SPEC_TEXTURES) const bool HAS_TEXTURES = true;
// The filter and the map kinds in use: with one filter it is a constant and the others fold
// away, and only the maps some material has are compiled in.
layout(constant_id = SPEC_FILTER_NEAREST) const bool HAS_NEAREST = true;
layout(constant_id = SPEC_FILTER_BILINEAR) const bool HAS_BILINEAR = true;
layout(constant_id = SPEC_FILTER_TRILINEAR) const bool HAS_TRILINEAR = true;
layout(constant_id = SPEC_FILTER_ANISOTROPIC) const bool HAS_ANISOTROPIC = true;
layout(constant_id = SPEC_MAP_FIRST + MAP_DIFFUSE) const bool HAS_DIFFUSE_MAP = true;
layout(constant_id = SPEC_MAP_FIRST + MAP_AMBIENT) const bool HAS_AMBIENT_MAP = true;
layout(constant_id = SPEC_MAP_FIRST + MAP_SPECULAR) const bool HAS_SPECULAR_MAP = true;
layout(constant_id = SPEC_MAP_FIRST + MAP_SHININESS) const bool HAS_SHININESS_MAP = true;
layout(constant_id = SPEC_MAP_FIRST + MAP_BUMP) const bool HAS_BUMP_MAP = true;
layout(constant_id = SPEC_MAP_FIRST + MAP_NORMAL) const bool HAS_NORMAL_MAP = true;

layout(std430, set = 0, binding = BIND_TEX_LEVELS) readonly buffer TexLevelsBlock { TexLevelGpu tex_levels[]; };
layout(std430, set = 0, binding = BIND_MAPS) readonly buffer MapsBlock { MapGpu maps[]; };
#ifdef ADDRESSES
// Texture coordinates and texels grow with the scene: reached by address, like the geometry.
BUFFER_REF(readonly, vec2, 8, uvs);
#define uvs (uvs_ref.v)
BUFFER_REF(readonly, uint, 4, texels);
#define texels (texels_ref.v)
void load_texture_addresses() {
    uvs_ref = uvs_t(frame.addr_uvs);
    texels_ref = texels_t(frame.addr_texels);
}
#else
layout(std430, set = 0, binding = BIND_UVS) readonly buffer UvsBlock { vec2 uvs[]; };
layout(std430, set = 0, binding = BIND_TEXELS) readonly buffer TexelsBlock { uint texels[]; };
void load_texture_addresses() {}
#endif

// Index i in [-1, n] brought into [0, n) by the WRAP_* mode: by one period (repeat), to the
// edge (clamp, and mirror, whose neighbour beyond an edge is the edge texel itself).
int wrap_index(int i, int n, uint mode) {
    if (mode != WRAP_REPEAT) return clamp(i, 0, n - 1);
    return i < 0 ? i + n : (i >= n ? i - n : i);
}

// A texture coordinate as the level lookups take it: the fractional part when repeating (so
// that texel indices stay within one period of the level), folded into [0, 1] when mirrored,
// bounded when clamping (the edge texel is taken anyway; the bound keeps the int conversion
// in range).
float wrap_coord(float t, uint mode) {
    if (mode == WRAP_CLAMP) return clamp(t, -1.0, 2.0);
    if (mode == WRAP_MIRROR) {
        float m = t - 2.0 * floor(t * 0.5);
        return m > 1.0 ? 2.0 - m : m;
    }
    return t - floor(t);
}

vec2 wrap_uv(vec2 uv, uvec2 mode) {
    return vec2(wrap_coord(uv.x, mode.x), wrap_coord(uv.y, mode.y));
}

vec4 fetch(uint off, int w, int x, int y) {
    return unpackUnorm4x8(texels[off + uint(y * w + x)]);
}

// A map's texture as the lookups need it, read once per map: where its levels lie, their
// number, the size of level 0 (level k is max(1, size >> k), as the loader halves) and the
// wrap mode.
struct MapTex {
    uint first;
    uint levels;
    ivec2 size;
    uvec2 wrap;  // WRAP_* of u and v
};

MapTex map_tex(uint slot) {
    MapTex t;
    t.first = maps[slot].first_level;
    t.levels = maps[slot].levels;
    t.size = ivec2(int(maps[slot].width), int(maps[slot].height));
    uint flags = maps[slot].flags;
    t.wrap = uvec2(flags & 3u, (flags >> MAP_WRAP_V_SHIFT) & 3u);
    return t;
}

ivec2 level_size(MapTex t, uint k) {
    return max(t.size >> ivec2(int(k)), ivec2(1));
}

// The index of the texel whose square contains uv, in a level of s texels with wrap modes
// `wrap` (row-major: y * s.x + x).
int nearest_texel(ivec2 s, uvec2 wrap, vec2 uv) {
    vec2 st = wrap_uv(uv, wrap);
    int x = wrap_index(int(floor(st.x * float(s.x))), s.x, wrap.x);
    int y = wrap_index(int(floor((1.0 - st.y) * float(s.y))), s.y, wrap.y);
    return y * s.x + x;
}

// The texel of level k whose square contains uv.
vec4 sample_nearest(MapTex t, uint k, vec2 uv) {
    uint off = tex_levels[t.first + k].offset;
    return unpackUnorm4x8(texels[off + uint(nearest_texel(level_size(t, k), t.wrap, uv))]);
}

// Bilinear between the four texel centres of level k around uv.
vec4 sample_bilinear(MapTex t, uint k, vec2 uv) {
    uint off = tex_levels[t.first + k].offset;
    ivec2 s = level_size(t, k);
    int w = s.x, h = s.y;
    uvec2 wrap = t.wrap;
    vec2 st = wrap_uv(uv, wrap);
    vec2 p = vec2(st.x * float(w), (1.0 - st.y) * float(h)) - 0.5;
    vec2 p0 = floor(p);
    vec2 f = p - p0;
    int x0 = wrap_index(int(p0.x), w, wrap.x), x1 = wrap_index(int(p0.x) + 1, w, wrap.x);
    int y0 = wrap_index(int(p0.y), h, wrap.y), y1 = wrap_index(int(p0.y) + 1, h, wrap.y);
    vec4 top = mix(fetch(off, w, x0, y0), fetch(off, w, x1, y0), f.x);
    vec4 bottom = mix(fetch(off, w, x0, y1), fetch(off, w, x1, y1), f.x);
    return mix(top, bottom, f.y);
}

// Bilinear on the levels floor(lod) and floor(lod) + 1, blended by the fraction of lod
// (clamped to the pyramid).
vec4 sample_trilinear(MapTex t, vec2 uv, float lod) {
    lod = clamp(lod, 0.0, float(t.levels - 1u));
    float lo = floor(lod);
    float frac = lod - lo;
    vec4 a = sample_bilinear(t, uint(lo), uv);
    if (frac > 0.0) a = mix(a, sample_bilinear(t, uint(lo) + 1u, uv), frac);
    return a;
}

// Map `slot` (maps[] index) at transformed texture coordinates uv, whose screen derivatives
// per pixel are dx and dy, with the frame's filter.
vec4 sample_map(uint slot, vec2 uv, vec2 dx, vec2 dy) {
    MapTex t = map_tex(slot);
    const bool one_filter = int(HAS_NEAREST) + int(HAS_BILINEAR) + int(HAS_TRILINEAR) + int(HAS_ANISOTROPIC) <= 1;
    const uint only_filter = HAS_NEAREST ? FILTER_NEAREST : (HAS_BILINEAR ? FILTER_BILINEAR : (HAS_TRILINEAR ? FILTER_TRILINEAR : FILTER_ANISOTROPIC));
    uint filter_mode = one_filter ? only_filter : frame.texture_filter;
    if (HAS_NEAREST && filter_mode == FILTER_NEAREST) return sample_nearest(t, 0u, uv);
    if (HAS_BILINEAR && filter_mode == FILTER_BILINEAR) return sample_bilinear(t, 0u, uv);
    vec2 size = vec2(t.size);
    // Footprint of the pixel on level 0, in texels, along the screen's x and y.
    float lx = length(dx * size), ly = length(dy * size);
    if (!HAS_ANISOTROPIC || filter_mode == FILTER_TRILINEAR) return sample_trilinear(t, uv, log2(max(lx, ly)));
    // Anisotropic: n samples spread over the major axis, each on the level of major / n.
    float major = max(lx, ly), minor = min(lx, ly);
    float n = major > 0.0 ? (minor > 0.0 ? min(ceil(major / minor), float(MAX_ANISOTROPY)) : float(MAX_ANISOTROPY)) : 1.0;
    float lod = log2(major / n);
    vec2 axis = lx >= ly ? dx : dy;
    vec4 sum = vec4(0.0);
    uint count = uint(n);
    for (uint k = 0u; k < count; ++k) {
        vec2 at = uv + axis * ((float(k) + 0.5) / n - 0.5);
        sum += sample_trilinear(t, at, lod);
    }
    return sum / n;
}

// A direction (a derivative) in texture coordinates through a map's transform `tr` and cross
// terms `cross` (MapGpu): its scale and a rotation's cross terms, without the offset.
vec2 transform_along(vec4 tr, vec2 cross, vec2 d) {
    return d * tr.xy + d.yx * cross;
}

// The same for map `slot`.
vec2 map_along(uint slot, vec2 d) {
    return transform_along(maps[slot].transform, vec2(maps[slot].cross_u, maps[slot].cross_v), d);
}

// Texture coordinates uv through map `slot`'s whole transform (MTL -s / -o, or
// KHR_texture_transform's offset, rotation and scale).
vec2 map_uv(uint slot, vec2 uv) {
    return map_along(slot, uv) + maps[slot].transform.zw;
}

// Map `slot` at untransformed texture coordinates uv with screen derivatives dx, dy.
vec4 map_at(uint slot, vec2 uv, vec2 dx, vec2 dy) {
    return sample_map(slot, map_uv(slot, uv), map_along(slot, dx), map_along(slot, dy));
}

// The bump map's slope (along u, along v) at transformed coordinates uv: central differences
// one level-0 texel apart of the bilinear height (red channel), halved to a difference per
// texel, times the strength (-bm): a height step of 1 from one texel to the next is a slope
// of bm, whatever the texture's resolution and the mesh's size.
vec2 bump_slope(uint slot, vec2 uv) {
    MapTex t = map_tex(slot);
    vec2 step = 1.0 / vec2(t.size);
    float hu = sample_bilinear(t, 0u, uv + vec2(step.x, 0.0)).r - sample_bilinear(t, 0u, uv - vec2(step.x, 0.0)).r;
    float hv = sample_bilinear(t, 0u, uv + vec2(0.0, step.y)).r - sample_bilinear(t, 0u, uv - vec2(0.0, step.y)).r;
    return maps[slot].strength * 0.5 * vec2(hu, hv);
}

// Applies the maps of material mi to the coefficients m and the unit normal N at the pixel of
// a triangle with texture coordinates t0, t1, t2 at its vertices (world positions p),
// perspective-correct barycentrics b and plane values l (b = l / (l.x + l.y + l.z)), whose
// gradients in pixels are g0, g1, g2 (every l_k is affine in the pixel position).
void apply_maps(uint mi, vec2 t0, vec2 t1, vec2 t2, vec3 p0, vec3 p1, vec3 p2, vec3 b, vec3 l,
                vec2 g0, vec2 g1, vec2 g2, inout MaterialGpu m, inout vec3 N) {
    load_texture_addresses();
    uint used = m.mode.w;
    vec2 uv = b.x * t0 + b.y * t1 + b.z * t2;
    // Analytic screen derivatives: u = sum(l_k u_k) / sum(l_k) with every l_k affine in the
    // pixel position (gradient g_k), so du/dx = (sum(g_k.x u_k) - u sum(g_k.x)) / S.
    float S = l.x + l.y + l.z;
    vec2 dx = (g0.x * t0 + g1.x * t1 + g2.x * t2 - uv * (g0.x + g1.x + g2.x)) / S;
    vec2 dy = (g0.y * t0 + g1.y * t1 + g2.y * t2 - uv * (g0.y + g1.y + g2.y)) / S;
    uint base = mi * MAP_KINDS;
    if (HAS_DIFFUSE_MAP && (used & (1u << MAP_DIFFUSE)) != 0u) m.kd.rgb *= map_at(base + MAP_DIFFUSE, uv, dx, dy).rgb;
    if (HAS_AMBIENT_MAP && (used & (1u << MAP_AMBIENT)) != 0u) m.ka.rgb *= map_at(base + MAP_AMBIENT, uv, dx, dy).rgb;
    if (HAS_SPECULAR_MAP && (used & (1u << MAP_SPECULAR)) != 0u) m.ks.rgb *= map_at(base + MAP_SPECULAR, uv, dx, dy).rgb;
    if (HAS_SHININESS_MAP && (used & (1u << MAP_SHININESS)) != 0u) m.ks.w *= map_at(base + MAP_SHININESS, uv, dx, dy).r;
    bool bump = HAS_BUMP_MAP && (used & (1u << MAP_BUMP)) != 0u;
    bool normal_map = HAS_NORMAL_MAP && (used & (1u << MAP_NORMAL)) != 0u;
    if (!bump && !normal_map) return;
    // The triangle's tangents dP/du and dP/dv, from its positions and texture coordinates.
    vec3 e1 = p1 - p0, e2 = p2 - p0;
    vec2 d1 = t1 - t0, d2 = t2 - t0;
    float det = d1.x * d2.y - d2.x * d1.y;
    if (!(abs(det) > 0.0)) return;  // no texture parametrisation: the normal stays
    vec3 Pu = (e1 * d2.y - e2 * d1.y) / det;
    vec3 Pv = (e2 * d1.x - e1 * d2.x) / det;
    if (bump) {
        // Blinn: N' = N + (F_u (N x P_v) - F_v (N x P_u)) / ((P_u x P_v) . N) for the height
        // F over the mesh's (u, v), whose derivative F_u is the slope times |P_u| (the sign
        // of -s mirrors it).
        uint slot = base + MAP_BUMP;
        vec4 tr = maps[slot].transform;
        vec2 F = bump_slope(slot, map_uv(slot, uv)) * vec2(length(Pu), length(Pv)) * sign(tr.xy);
        float s = dot(cross(Pu, Pv), N);
        if (abs(s) > 0.0) {
            vec3 bumped = N + (F.x * cross(N, Pv) - F.y * cross(N, Pu)) / s;
            float len = length(bumped);
            if (len > 0.0) N = bumped / len;
        }
    }
    if (normal_map) {
        uint slot = base + MAP_NORMAL;
        vec4 tr = maps[slot].transform;
        vec3 c = map_at(slot, uv, dx, dy).rgb * 2.0 - 1.0;
        // Tangent frame: the tangent along the transformed u made orthogonal to N, the
        // bitangent N x T turned towards the tangent along the transformed v.  Those tangents
        // are [dP/du' dP/dv'] = [Pu Pv] A^-1 for the transform's matrix A, up to the positive
        // factor 1 / |det A| (so a negative -s flips the axis it scales).
        float su = tr.x, sv = tr.y, cu = maps[slot].cross_u, cv = maps[slot].cross_v;
        float s = sign(su * sv - cu * cv);
        vec3 Tu = (Pu * sv - Pv * cv) * s, Tv = (Pv * su - Pu * cu) * s;
        vec3 T = Tu - N * dot(N, Tu);
        float lt = length(T);
        if (lt > 0.0) {
            T /= lt;
            vec3 B = cross(N, T);
            if (dot(B, Tv) < 0.0) B = -B;
            vec3 mapped = T * c.x + B * c.y + N * c.z;
            float len = length(mapped);
            if (len > 0.0) N = mapped / len;
        }
    }
}
