#version 450
// shade stage: one workgroup per non-empty tile, one invocation per pixel, shading each visible
// pixel exactly once.  Empty tiles cost nothing: the host clears the image to the background.
// Consumes: tile_list[] (from binning), depth_id[] (from fill), interp[] (from setup), world[]
// (from vertex), materials, lights; for textured materials the texture coordinates the vertex
// stage put in world[], maps[], tex_levels[] and texels[] (texture.glsl).  Produces: color[]
// (RGBA8, packUnorm4x8).
// The material's model picks where the equation (lighting.glsl) is evaluated; a wireframe is
// blended over the result (or over the background) near the triangle's polygon edges.
#extension GL_KHR_shader_subgroup_arithmetic : require
#include "common.glsl"
#include "lighting.glsl"
#include "texture.glsl"
layout(local_size_x = TILE_SIZE, local_size_y = TILE_SIZE) in;

#include "wide.glsl"

// Position and normal (xyz) of world vertex i, in one load, and the texture coordinates the
// vertex stage put in their w.
void world_position_normal(uint i, out vec3 p, out vec3 n, out vec2 uv) {
    u64vec4 w = world_wide[WORLD_WORDS * i];
    vec4 pw = as_vec4(w.xy), nw = as_vec4(w.zw);
    p = pw.xyz;
    n = nw.xyz;
    uv = vec2(pw.w, nw.w);
}

// Material mi, in two loads; with one material in the scene, from the frame's uniforms.
MaterialGpu material_at(uint mi) {
    if (!MATERIALS_VARY) {
        return MaterialGpu(frame.material_ka, frame.material_kd, frame.material_ks, frame.material_mode);
    }
    u64vec4 a = materials_wide[mi].ka_kd, b = materials_wide[mi].ks_mode;
    MaterialGpu m;
    m.ka = as_vec4(a.xy);
    m.kd = as_vec4(a.zw);
    m.ks = as_vec4(b.xy);
    m.mode = as_uvec4(b.zw);
    return m;
}

vec3 shade_point(vec2 at, uint t);
float wire_weight(uint t, vec3 l, uint flags);
vec3 shade_surface(uint t, vec3 b, vec3 l, uint flags, uint mi, uvec3 i);
void resolve_samples(uvec2 px, uint idx, bool inside);

void main() {
    load_addresses();
    // With the empty-tile skip off, every tile of the band gets a workgroup.
    uint tile = (frame.skips & SKIP_EMPTY_TILES) != 0u ? tile_list[linear_group()] : linear_group();
    // px: the pixel in the image; buffers hold the current band only.
    uvec2 px = uvec2(tile % frame.tiles_x, tile / frame.tiles_x) * TILE_SIZE + gl_LocalInvocationID.xy;
    px.y += frame.band_y0;
    bool inside = px.x < frame.width && px.y < frame.band_y0 + frame.band_rows;
    uint idx = (px.y - frame.band_y0) * frame.width + px.x;
    if (MULTISAMPLE) {
        resolve_samples(px, idx, inside);
        return;
    }
    // The visible triangle, loaded once: every per-lane load counts on lavapipe.  Covered by a
    // triangle of this chunk: ids [push.first, push.first + push.count) (all of the frame's
    // triangles when it is one chunk; the background's NO_TRIANGLE never is).
    uint id = inside ? uint(depth_id[idx] & 0xFFFFFFFFul) : NO_TRIANGLE;
    bool covered = id - push.first < push.count;
    uint t = id - push.first;  // the chunk's interp[] slot
    // One atomic per subgroup: every lane takes part (no early return before this).
    uint shaded = subgroupAdd(covered ? 1u : 0u);
    if (subgroupElect() && shaded > 0u) atomicAdd(counters.pixels_shaded, shaded);
    if (covered) color[idx] = packUnorm4x8(vec4(shade_point(vec2(px) + 0.5, t), 1.0));
}

// Sample s's offset from its pixel's top-left corner, in pixels (exact: multiples of 1/16).
vec2 sample_offset(uint s) {
    uint pos = (frame.sample_positions[s / 4u] >> (8u * (s % 4u))) & 0xFFu;
    return vec2(pos & 15u, pos >> 4u) / float(SAMPLE_GRID);
}

// The pixel px of a multi-sampled frame (contract step 8): each triangle visible at its
// samples is shaded once, at the pixel centre when it covers every sample, else at the
// centroid of the samples it covers, which lies inside the triangle, so no attribute is
// extrapolated beyond it (or, with SAMPLE_SHADE_EACH, every covered sample at its position);
// the pixel is the mean of its samples' colours, uncovered samples taking the background.
void resolve_samples(uvec2 px, uint idx, bool inside) {
    uint n = frame.samples;
    uint plane = frame.width * frame.band_rows;  // one sample's plane of depth_id[]
    uint ids[MAX_SAMPLES];
    uint covered = 0u;  // bit s: sample s shows a triangle of this chunk
    for (uint s = 0u; s < n; ++s) {
        ids[s] = inside ? uint(depth_id[s * plane + idx] & 0xFFFFFFFFul) : NO_TRIANGLE;
        if (ids[s] - push.first < push.count) covered |= 1u << s;
    }
    bool each = (frame.sample_mode.x & SAMPLE_SHADE_EACH) != 0u;
    vec3 sum = float(n - uint(bitCount(covered))) * frame.background.rgb;
    uint shaded = 0u;
    // Each pass takes the lowest sample left and every sample of its triangle: at most n.
    for (uint left = covered; left != 0u;) {
        uint s = uint(findLSB(left));
        uint group = 1u << s;
        if (!each) {
            for (uint k = s + 1u; k < n; ++k) {
                if (ids[k] == ids[s]) group |= 1u << k;
            }
        }
        left &= ~group;
        uint count = uint(bitCount(group));
        vec2 at = vec2(px) + 0.5;
        if (count < n) {
            vec2 c = vec2(0.0);
            for (uint k = 0u; k < n; ++k) {
                if ((group & (1u << k)) != 0u) c += sample_offset(k);
            }
            at = vec2(px) + c / float(count);
        }
        sum += float(count) * shade_point(at, ids[s] - push.first);
        ++shaded;
    }
    uint total = subgroupAdd(shaded);
    if (subgroupElect() && total > 0u) atomicAdd(counters.pixels_shaded, total);
    if (covered != 0u) color[idx] = packUnorm4x8(vec4(sum / float(n), 1.0));
}

// The colour (clamped to [0, 1]) of triangle t (its interp[] slot) at the image point `at`
// (pixel x's centre is x + 0.5).
vec3 shade_point(vec2 at, uint t) {
    // The planes in three loads and (material, flags, vertex slots) in one: every load is paid
    // per lane on lavapipe, and loads, not the arithmetic, dominate this stage.
    vec2 origin = as_vec4(interp_wide[t].origin_depth.xy).xy;
    u64vec4 l01 = interp_wide[t].l0_l1;
    vec3 l0 = as_vec4(l01.xy).xyz, l1 = as_vec4(l01.zw).xyz;
    vec3 l2 = as_vec4(interp_wide[t].l2_flat.xy).xyz;
    u64vec4 tail = interp_wide[t].tail;
    uvec2 material_flags = unpackUint2x32(tail.x);
    uvec3 verts = uvec3(unpackUint2x32(tail.y), unpackUint2x32(tail.z).x);
    vec3 d = vec3(at - origin, 1.0);
    // b_i / w at this point; normalising gives the perspective-correct barycentrics.
    vec3 l = vec3(dot(l0, d), dot(l1, d), dot(l2, d));
    vec3 b = l / (l.x + l.y + l.z);
    uint flags = material_flags.y;
    vec3 I = HAS_WIRE && frame.wire_mode == WIRE_ALONE ? frame.background.rgb : shade_surface(t, b, l, flags, material_flags.x, verts);
    if (HAS_WIRE && frame.wire_mode != WIRE_OFF) I = mix(clamp(I, 0.0, 1.0), frame.wire.rgb, wire_weight(t, l, flags));
    return clamp(I, 0.0, 1.0);
}

// Weight of the wireframe colour at a pixel where the planes of triangle t have the values l
// (b_i / w); t is its interp[] slot.  The edge opposite vertex j is the line l_j = 0, and l_j is affine in
// screen space, so |l_j| / |grad l_j| is the pixel centre's distance to it in pixels, exactly
// the distance to the projected input edge, however the triangle was clipped.
float wire_weight(uint t, vec3 l, uint flags) {
    uint bits = flags >> INTERP_EDGE_SHIFT;
    float dist = 1e30;
    // Edge k runs from vertex k to k + 1: opposite vertex (k + 2) % 3.
    vec2 g0 = interp[t].l0.xy, g1 = interp[t].l1.xy, g2 = interp[t].l2.xy;
    if ((bits & 2u) != 0u && dot(g0, g0) > 0.0) dist = min(dist, abs(l.x) / length(g0));
    if ((bits & 4u) != 0u && dot(g1, g1) > 0.0) dist = min(dist, abs(l.y) / length(g1));
    if ((bits & 1u) != 0u && dot(g2, g2) > 0.0) dist = min(dist, abs(l.z) / length(g2));
    return clamp(0.5 * frame.wire.w + 0.5 - dist, 0.0, 1.0);
}

// The lit colour of the triangle in interp[t], with interpolation flags `flags`, material mi
// and its vertices in world[] slots i, at perspective-correct barycentrics b (plane values l).
vec3 shade_surface(uint t, vec3 b, vec3 l, uint flags, uint mi, uvec3 i) {
    uint i0 = i.x, i1 = i.y, i2 = i.z;
    // With one shading model in the scene the model is a constant and the others fold away.
    const bool one_model = int(HAS_FLAT) + int(HAS_GOURAUD) + int(HAS_PHONG) <= 1;
    const uint only_model = HAS_FLAT ? SHADING_FLAT : (HAS_GOURAUD ? SHADING_GOURAUD : SHADING_PHONG);
    uint shading = one_model ? only_model : unpackUint2x32(materials_wide[mi].ks_mode.z).x;  // mode.x
    float side = (flags & INTERP_BACK) != 0u ? -1.0 : 1.0;  // back face, two-sided
    vec3 I;
    if (shading == SHADING_GOURAUD) {
        vec3 c0 = side > 0.0 ? world[i0].color_front.rgb : world[i0].color_back.rgb;
        vec3 c1 = side > 0.0 ? world[i1].color_front.rgb : world[i1].color_back.rgb;
        vec3 c2 = side > 0.0 ? world[i2].color_front.rgb : world[i2].color_back.rgb;
        I = b.x * c0 + b.y * c1 + b.z * c2;
    } else if (shading == SHADING_FLAT) {
        I = interp[t].flat_color.rgb;  // one colour per triangle, from setup
    } else {
        // Phong and toon: interpolated position and normal, the equation at the pixel.
        vec3 p0, p1, p2, n0, n1, n2;
        vec2 w0, w1, w2;
        world_position_normal(i0, p0, n0, w0);
        world_position_normal(i1, p1, n1, w1);
        world_position_normal(i2, p2, n2, w2);
        vec3 P = b.x * p0 + b.y * p1 + b.z * p2;
        vec3 N = b.x * n0 + b.y * n1 + b.z * n2;
        float len = length(N);
        if (!(len > 1e-12)) {
            // Opposite vertex normals cancelled: fall back to the geometric normal.
            N = cross(p1 - p0, p2 - p0);
            len = length(N);
        }
        N = len > 0.0 ? side * N / len : vec3(0.0);
        MaterialGpu m = material_at(mi);
        if (HAS_TEXTURES && m.mode.w != 0u) {
            // Texture maps (texture.glsl) change a copy of the coefficients and the normal; the
            // texture coordinates ride in the w of the world position and normal.
            apply_maps(t, mi, w0, w1, w2, p0, p1, p2, b, l, m, N);
        }
        I = illuminate(m, P, N);
    }
    return I;
}
