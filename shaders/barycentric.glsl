// The perspective-correct barycentrics of a triangle at an image point, rebuilt from its three
// clip positions: shade evaluates the visible triangle with them, and fill the alpha test of
// cut-outs (cutout.glsl).  Needs frame (common.glsl).

// The planes of the triangle with clip positions c0, c1, c2 at the image point `at` (pixel x's
// centre is x + 0.5): l_i, proportional to b_i / w (b the perspective-correct barycentrics, w
// the point's clip w), so b = l / (l.x + l.y + l.z), and each l_i's gradient g_i in pixels
// (l_i is affine in screen space).  With n the point in normalised device coordinates,
// l_i = det((n, 1), V_j, V_k) over the homogeneous 2D positions V = (x, y, w) of the other two
// vertices: the 2D cross product of their offsets r = xy - n w from the point's ray (2D
// homogeneous rasterization, Olano and Greer 1997).  It needs no division by w, so it holds for
// triangles that cross the near plane too, and the offsets from the point keep f32
// cancellation small.  Each vertex is first scaled by a power of two 2^-e_i to components of
// at most 1 (so a vertex at 1e30 next to ones at 1 neither overflows nor underflows a product),
// which multiplies l_i by 2^-(e_j + e_k); multiplying each l_i by 2^(E - e_i) (E the smallest
// e, so the factor is at most 1) undoes it up to the common factor 2^(E - e_0 - e_1 - e_2),
// which changes no ratio.  Setup's planes
// were fitted through three points instead; the values agree to f32 rounding (the contract,
// src/raster.rs, step 8).
void barycentric_planes(vec4 c0, vec4 c1, vec4 c2, vec2 at, out vec3 l, out vec2 g0, out vec2 g1, out vec2 g2) {
    vec3 x = vec3(c0.x, c1.x, c2.x), y = vec3(c0.y, c1.y, c2.y), w = vec3(c0.w, c1.w, c2.w);
    ivec3 e;
    frexp(max(max(abs(x), abs(y)), abs(w)), e);
    x = ldexp(x, -e);
    y = ldexp(y, -e);
    w = ldexp(w, -e);
    // The exponent of l_i's factor: E - e_i.
    ivec3 back = min(e.x, min(e.y, e.z)) - e;
    vec2 scale = 2.0 / vec2(frame.width, frame.height);
    vec2 n = at * scale - 1.0;
    vec3 rx = x - n.x * w, ry = y - n.y * w;
    // Component i from vertices j = i + 1 and k = i + 2.
    vec3 rxj = rx.yzx, ryj = ry.yzx, wj = w.yzx;
    vec3 rxk = rx.zxy, ryk = ry.zxy, wk = w.zxy;
    l = ldexp(rxj * ryk - ryj * rxk, back);
    vec3 gx = ldexp((wk * ryj - wj * ryk) * scale.x, back);
    vec3 gy = ldexp((wj * rxk - wk * rxj) * scale.y, back);
    g0 = vec2(gx.x, gy.x);
    g1 = vec2(gx.y, gy.y);
    g2 = vec2(gx.z, gy.z);
}
