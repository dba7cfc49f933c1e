#version 450
// shade stage: one workgroup per non-empty tile, one invocation per pixel, shading each visible
// pixel exactly once.  Empty tiles cost nothing: the host clears the image to the background.
// Consumes: tile_list[] (from binning), depth_id[] (from fill: the visibility buffer),
// tris[] (from setup: each drawn triangle's vertex slots, material and flags), clip[] and
// world[] (from vertex), materials, lights; for textured materials the texture coordinates the
// vertex stage put in world[], maps[], tex_levels[] and texels[] (texture.glsl).  Produces:
// color[] (RGBA8, packUnorm4x8).
// The visible triangle is rebuilt at each shaded point from its vertices' clip positions
// (barycentric_planes): nothing is evaluated per input triangle that only a visible pixel
// needs.
// The material's model picks where the equation (lighting.glsl) is evaluated; a wireframe is
// blended over the result (or over the background) near the triangle's polygon edges.
#extension GL_KHR_shader_subgroup_arithmetic : require
#include "common.glsl"
#include "lighting.glsl"
#include "texture.glsl"
#include "barycentric.glsl"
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
float wire_weight(vec3 l, vec2 g0, vec2 g1, vec2 g2, uint flags);
vec3 shade_surface(vec3 b, vec3 l, vec2 g0, vec2 g1, vec2 g2, uint flags, uint mi, uvec3 i);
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
    uint t = id - push.first;  // the chunk's tris[] entry
    // One atomic per subgroup: every lane takes part (no early return before this).
    uint shaded = subgroupAdd(covered ? 1u : 0u);
    if (subgroupElect() && shaded > 0u) atomicAdd(counters.pixels_shaded, shaded);
    if (covered) color[idx] = packUnorm4x8(vec4(shade_point(vec2(px) + 0.5, t), 1.0));
}

// The clip[] and world[] slots of the vertices of the triangle in tris[t].
uvec3 vertex_slots(uint t) {
    return as_uvec4(tris_wide[t].slots_info).xyz;
}

// Whether the triangle in tris[t] is flat-shaded.
bool flat_shaded(uint t) {
    if (!HAS_FLAT) return false;
    if (!HAS_GOURAUD && !HAS_PHONG) return true;  // flat is the scene's only model
    uint mi = as_uvec4(tris_wide[t].slots_info).w >> TRI_MATERIAL_SHIFT;
    return (MATERIALS_VARY ? unpackUint2x32(materials_wide[mi].ks_mode.z).x : frame.material_mode.x) == SHADING_FLAT;
}

// Sample s's offset from its pixel's top-left corner, in pixels (exact: multiples of 1/16).
vec2 sample_offset(uint s) {
    return vec2(sample_grid_position(s)) / float(SAMPLE_GRID);
}

// The pixel px of a multi-sampled frame (contract step 8): each triangle visible at its
// samples is shaded once, at the pixel centre when it covers every sample, else at the
// centroid of the samples it covers, which lies inside the triangle, so no attribute is
// extrapolated beyond it (or, with SAMPLE_SHADE_EACH, every covered sample at its position);
// the pixel is the mean of its samples' colours, uncovered samples taking the background.
// The ids of up to MAX_SAMPLES (16) samples, in vector registers: a local array indexed by
// the sample would live in per-lane scratch memory, paid like a load on lavapipe, while a
// vector component picked by a variable index is a register select.
struct SampleIds {
    uvec4 q0, q1, q2, q3;
};

uint id_of(SampleIds ids, uint s) {
    uvec4 q = s < 8u ? (s < 4u ? ids.q0 : ids.q1) : (s < 12u ? ids.q2 : ids.q3);
    return q[s & 3u];
}

// Removes from `left` (covered samples not yet shaded) the group of its lowest sample
// (contract step 8): `id` its triangle, `at` where it is shaded; returns its sample count.
// `same`: every sample of the pixel shows one triangle.
uint take_group(SampleIds ids, uvec2 px, bool same, inout uint left, out uint id, out vec2 at) {
    uint n = frame.samples;
    uint s = uint(findLSB(left));
    id = id_of(ids, s);
    bool each = (frame.sample_mode.x & SAMPLE_SHADE_EACH) != 0u;
    if (same && !each) {
        left = 0u;
        at = vec2(px) + 0.5;
        return n;
    }
    uint group = 1u << s;
    vec2 c = sample_offset(s);
    if (!each) {
        // With merged surfaces, triangles sharing a vertex with id join its group.  The first
        // two other triangles among the samples left are looked at (a load each, outside the
        // loops; two cover the pixels where three triangles meet): a fourth one, rare, is a
        // group of its own.
        uint o1 = id, o2 = id;
        for (uint k = s + 1u; k < n; ++k) {
            uint u = id_of(ids, k);
            if ((left & (1u << k)) == 0u || u == id) continue;
            if (o1 == id) o1 = u;
            else if (o2 == id && u != o1) o2 = u;
        }
        bool j1 = false, j2 = false;
        if (o1 != id && (frame.sample_mode.x & SAMPLE_MERGE_SURFACES) != 0u && !flat_shaded(id - push.first)) {
            uvec3 tv = vertex_slots(id - push.first), v1 = vertex_slots(o1 - push.first);
            j1 = any(equal(v1.xxx, tv)) || any(equal(v1.yyy, tv)) || any(equal(v1.zzz, tv));
            if (o2 != id) {
                uvec3 v2 = vertex_slots(o2 - push.first);
                j2 = any(equal(v2.xxx, tv)) || any(equal(v2.yyy, tv)) || any(equal(v2.zzz, tv));
            }
        }
        for (uint k = s + 1u; k < n; ++k) {
            uint u = id_of(ids, k);
            if ((left & (1u << k)) != 0u && (u == id || (j1 && u == o1) || (j2 && u == o2))) {
                group |= 1u << k;
                c += sample_offset(k);
            }
        }
    }
    left &= ~group;
    uint count = uint(bitCount(group));
    at = count == n ? vec2(px) + 0.5 : vec2(px) + c / float(count);
    return count;
}

void resolve_samples(uvec2 px, uint idx, bool inside) {
    uint n = frame.samples;
    // The pixel's samples are contiguous: one load for 2 or 4 of them (wide.glsl), whose low
    // words are the ids.
    SampleIds ids = SampleIds(uvec4(NO_TRIANGLE), uvec4(NO_TRIANGLE), uvec4(NO_TRIANGLE), uvec4(NO_TRIANGLE));
    if (inside) {
        if (n == 1u) {
            ids.q0.x = uint(depth_id[idx] & 0xFFFFFFFFul);  // the general variant at one sample
        } else if (n == 2u) {
            ids.q0.xy = uvec2(depth_pair[idx]);
        } else {
            uint words = n / 4u;
            ids.q0 = uvec4(depth_wide[idx * words]);
            if (words > 1u) ids.q1 = uvec4(depth_wide[idx * words + 1u]);
            if (words > 2u) {
                ids.q2 = uvec4(depth_wide[idx * words + 2u]);
                ids.q3 = uvec4(depth_wide[idx * words + 3u]);
            }
        }
    }
    uint first = ids.q0.x;
    uint covered = 0u;  // bit s: sample s shows a triangle of this chunk
    bool same = true;
    for (uint s = 0u; s < n; ++s) {
        uint id = id_of(ids, s);
        same = same && id == first;
        if (id - push.first < push.count) covered |= 1u << s;
    }
    vec3 sum = float(n - uint(bitCount(covered))) * frame.background.rgb;
    uint shaded = 0u;
    // One pass a group, taking the lowest sample left and every sample of its group: at most n
    // passes, one for an interior pixel (one triangle on every sample, shaded at the centre as
    // with one sample) and for most pixels on a triangle edge.  lavapipe runs every branch of
    // a subgroup with a mask instead of jumping over it, so the code must hold one call of
    // shade_point, in a loop whose test comes last: each subgroup then pays as many passes as
    // its most divided pixel, and no masked pass more (a test before the body, or a second
    // call for the other groups, costs a whole shading each time).
    uint left = covered;
    do {
        if (left != 0u) {
            uint id;
            vec2 at;
            uint count = take_group(ids, px, same, left, id, at);
            sum += float(count) * shade_point(at, id - push.first);
            ++shaded;
        }
    } while (left != 0u);
    uint total = subgroupAdd(shaded);
    if (subgroupElect() && total > 0u) atomicAdd(counters.pixels_shaded, total);
    if (covered != 0u) color[idx] = packUnorm4x8(vec4(sum / float(n), 1.0));
}

// The colour (clamped to [0, 1]) of triangle t (its tris[] entry) at the image point `at`.
vec3 shade_point(vec2 at, uint t) {
    // The entry in one load, the three clip positions in three: every load is paid per lane on
    // lavapipe, and loads, not the arithmetic, dominate this stage.
    uvec4 entry = as_uvec4(tris_wide[t].slots_info);
    uvec3 verts = entry.xyz;
    uint flags = entry.w & ((1u << TRI_MATERIAL_SHIFT) - 1u);
    uint mi = entry.w >> TRI_MATERIAL_SHIFT;
    vec3 l;
    vec2 g0, g1, g2;
    barycentric_planes(clip[verts.x], clip[verts.y], clip[verts.z], at, l, g0, g1, g2);
    float S = l.x + l.y + l.z;
    // S is 0 only for a triangle of no projected area, which covers no pixel centre exactly;
    // snapping may still give it one.
    vec3 b = S != 0.0 ? l / S : vec3(1.0 / 3.0);
    vec3 I = HAS_WIRE && frame.wire_mode == WIRE_ALONE ? frame.background.rgb : shade_surface(b, l, g0, g1, g2, flags, mi, verts);
    if (HAS_WIRE && frame.wire_mode != WIRE_OFF) I = mix(clamp(I, 0.0, 1.0), frame.wire.rgb, wire_weight(l, g0, g1, g2, flags));
    return clamp(I, 0.0, 1.0);
}

// Weight of the wireframe colour at a point where a triangle's planes have the values l and
// gradients g (barycentric_planes).  The edge opposite vertex j is the line l_j = 0, and l_j is
// affine in screen space, so |l_j| / |grad l_j| is the point's distance to it in pixels,
// exactly the distance to the projected input edge, however the triangle was clipped.
float wire_weight(vec3 l, vec2 g0, vec2 g1, vec2 g2, uint flags) {
    uint bits = flags >> TRI_EDGE_SHIFT;
    float dist = 1e30;
    // Edge k runs from vertex k to k + 1: opposite vertex (k + 2) % 3.
    if ((bits & 2u) != 0u && dot(g0, g0) > 0.0) dist = min(dist, abs(l.x) / length(g0));
    if ((bits & 4u) != 0u && dot(g1, g1) > 0.0) dist = min(dist, abs(l.y) / length(g1));
    if ((bits & 1u) != 0u && dot(g2, g2) > 0.0) dist = min(dist, abs(l.z) / length(g2));
    return clamp(0.5 * frame.wire.w + 0.5 - dist, 0.0, 1.0);
}

// The lit colour of a triangle with TRI_* flags `flags`, material mi and its vertices in
// world[] slots i, at perspective-correct barycentrics b (plane values l, gradients g).
vec3 shade_surface(vec3 b, vec3 l, vec2 g0, vec2 g1, vec2 g2, uint flags, uint mi, uvec3 i) {
    uint i0 = i.x, i1 = i.y, i2 = i.z;
    // With one shading model in the scene the model is a constant and the others fold away.
    const bool one_model = int(HAS_FLAT) + int(HAS_GOURAUD) + int(HAS_PHONG) <= 1;
    const uint only_model = HAS_FLAT ? SHADING_FLAT : (HAS_GOURAUD ? SHADING_GOURAUD : SHADING_PHONG);
    uint shading = one_model ? only_model : unpackUint2x32(materials_wide[mi].ks_mode.z).x;  // mode.x
    float side = (flags & TRI_BACK) != 0u ? -1.0 : 1.0;  // back face, two-sided
    vec3 I;
    if (shading == SHADING_GOURAUD) {
        vec3 c0 = side > 0.0 ? gouraud[i0].front.rgb : gouraud[i0].back.rgb;
        vec3 c1 = side > 0.0 ? gouraud[i1].front.rgb : gouraud[i1].back.rgb;
        vec3 c2 = side > 0.0 ? gouraud[i2].front.rgb : gouraud[i2].back.rgb;
        I = b.x * c0 + b.y * c1 + b.z * c2;
    } else if (shading == SHADING_FLAT) {
        // One colour per triangle: the equation at the centroid with the face normal
        // (counter-clockwise front; negated for back faces).
        vec3 p0 = world[i0].position.xyz, p1 = world[i1].position.xyz, p2 = world[i2].position.xyz;
        vec3 N = cross(p1 - p0, p2 - p0);
        float len = length(N);
        I = illuminate(material_at(mi), (p0 + p1 + p2) / 3.0, len > 0.0 ? side * N / len : vec3(0.0));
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
            apply_maps(mi, w0, w1, w2, p0, p1, p2, b, l, g0, g1, g2, m, N);
        }
        I = illuminate(m, P, N);
    }
    return I;
}
