//! Procedural meshes.
//!
//! Every mesh here is counter-clockwise seen from outside (the front), with unit normals
//! that point outward, computed analytically where the surface has a closed form.  The
//! closed ones ([`uv_sphere`], [`icosphere`], [`torus`]) are watertight once welded by
//! position (the UV sphere and the torus repeat their seams for the texture coordinates):
//! every edge belongs to exactly two triangles, traversed in opposite directions.
//!
//! [`uv_sphere`], [`cube`], [`plane`] and [`torus`] carry texture coordinates
//! ([`Mesh::uvs`]); [`icosphere`] and [`triangle_soup`] have none.
//!
//! The meshes made of quads ([`plane`], [`cube`], [`torus`] and the bands of [`uv_sphere`])
//! cut each quad into two triangles and mark the diagonal as no polygon edge in
//! [`Mesh::polygon_edges`], so a wireframe shows the quads; [`icosphere`] and
//! [`triangle_soup`] are made of triangles and leave the list empty.
//!
//! Counts are clamped to a sensible range (documented per function) so that no argument can
//! produce a degenerate topology or vertex indices that overflow `u32`.  Sizes are used as
//! given: they should be finite and positive.

use super::Mesh;
use glam::{Vec2, Vec3};
use std::collections::HashMap;
use std::f32::consts::{PI, TAU};

/// Upper bound on every segment / ring / side count, so that vertex indices fit in `u32`.
pub const MAX_SEGMENTS: u32 = 1 << 15;

/// Upper bound on the subdivision level of [`icosphere`] (10 gives ~21 million triangles).
pub const MAX_SUBDIVISIONS: u32 = 10;

/// A UV sphere of the given radius around the origin, poles on the y axis.
///
/// `segments` (clamped to 3..=[`MAX_SEGMENTS`]) vertices per ring of latitude, `rings`
/// (clamped to 2..=[`MAX_SEGMENTS`]) bands from pole to pole, with texture coordinates
/// (u around the y axis, v from the south pole at 0 to the north pole at 1).  The seam
/// column and the poles are repeated for their texture coordinates, at exactly the same
/// positions, so the mesh is watertight once welded by position:
/// `(segments + 1) * (rings - 1) + 2 * segments` vertices and `2 * segments * (rings - 1)`
/// triangles.
///
/// ```
/// use fiatlux::scene::procedural::uv_sphere;
/// let sphere = uv_sphere(1.0, 32, 16);
/// assert_eq!(sphere.positions.len(), 33 * 15 + 2 * 32);
/// assert_eq!(sphere.triangles.len(), 2 * 32 * 15);
/// assert!(sphere.validate().is_ok());
/// ```
pub fn uv_sphere(radius: f32, segments: u32, rings: u32) -> Mesh {
    let segments = segments.clamp(3, MAX_SEGMENTS);
    let rings = rings.clamp(2, MAX_SEGMENTS);
    let mut mesh = Mesh::default();
    let mut push = |n: Vec3, uv: Vec2| {
        let n = n.normalize();
        mesh.positions.push(n * radius);
        mesh.normals.push(n);
        mesh.uvs.push(uv);
    };
    // u = s / segments around the y axis (the seam column s = segments repeats s = 0 with
    // u = 1), v = 1 at the north pole down to 0 at the south pole.  Each pole has one vertex
    // per segment, at the middle of its u range, so that the cap triangles are not sheared.
    let column = |s: u32| s as f32 / segments as f32;
    for s in 0..segments {
        push(Vec3::Y, Vec2::new(column(s) + 0.5 / segments as f32, 1.0));
    }
    for r in 1..rings {
        let (st, ct) = (PI * r as f32 / rings as f32).sin_cos();
        for s in 0..=segments {
            // The seam's angle is that of column 0 exactly, so the two columns coincide.
            let (sp, cp) = (TAU * (s % segments) as f32 / segments as f32).sin_cos();
            let v = 1.0 - r as f32 / rings as f32;
            push(Vec3::new(st * cp, ct, -st * sp), Vec2::new(column(s), v));
        }
    }
    for s in 0..segments {
        push(-Vec3::Y, Vec2::new(column(s) + 0.5 / segments as f32, 0.0));
    }

    let ring = |r: u32, s: u32| segments + r * (segments + 1) + s;
    let south = |s: u32| segments + (rings - 1) * (segments + 1) + s;
    // The pole caps are true triangles; each quad between two rings is cut along its
    // diagonal a-d, edge 2 of the first triangle and edge 0 of the second.
    for s in 0..segments {
        mesh.triangles.push([s, ring(0, s), ring(0, s + 1)]);
        mesh.polygon_edges.push(0b111);
    }
    for r in 0..rings - 2 {
        for s in 0..segments {
            let (a, b) = (ring(r, s), ring(r, s + 1));
            let (c, d) = (ring(r + 1, s), ring(r + 1, s + 1));
            mesh.triangles.push([a, c, d]);
            mesh.triangles.push([a, d, b]);
            mesh.polygon_edges.extend([0b011, 0b110]);
        }
    }
    for s in 0..segments {
        mesh.triangles
            .push([ring(rings - 2, s), south(s), ring(rings - 2, s + 1)]);
        mesh.polygon_edges.push(0b111);
    }
    mesh
}

/// A sphere made by subdividing an icosahedron `subdivisions` times (clamped to
/// 0..=[`MAX_SUBDIVISIONS`]), each time splitting every triangle into four and pushing the
/// new vertices onto the sphere.  Triangles are nearly uniform in size, unlike a UV
/// sphere's; vertices are shared, so it is watertight: `20 * 4^subdivisions` triangles.
///
/// ```
/// use fiatlux::scene::procedural::icosphere;
/// let sphere = icosphere(2.0, 3);
/// assert_eq!(sphere.triangles.len(), 20 * 64);
/// assert!(sphere.validate().is_ok());
/// ```
pub fn icosphere(radius: f32, subdivisions: u32) -> Mesh {
    let subdivisions = subdivisions.min(MAX_SUBDIVISIONS);
    let t = (1.0 + 5f32.sqrt()) / 2.0;
    // The 12 vertices (0, ±1, ±t) and their cyclic permutations.
    let mut dirs: Vec<Vec3> = Vec::new();
    for a in [-1.0, 1.0] {
        for b in [-t, t] {
            dirs.push(Vec3::new(0.0, a, b));
            dirs.push(Vec3::new(a, b, 0.0));
            dirs.push(Vec3::new(b, 0.0, a));
        }
    }
    // The faces are the triples of mutually adjacent vertices (edge length 2), oriented so
    // that the winding's normal points away from the centre.
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    let adjacent = |i: usize, j: usize| (dirs[i].distance(dirs[j]) - 2.0).abs() < 1e-3;
    for i in 0..12 {
        for j in i + 1..12 {
            for k in j + 1..12 {
                if adjacent(i, j) && adjacent(j, k) && adjacent(i, k) {
                    let normal = (dirs[j] - dirs[i]).cross(dirs[k] - dirs[i]);
                    let (a, b, c) = (i as u32, j as u32, k as u32);
                    if normal.dot(dirs[i]) > 0.0 {
                        triangles.push([a, b, c]);
                    } else {
                        triangles.push([a, c, b]);
                    }
                }
            }
        }
    }
    debug_assert_eq!(triangles.len(), 20);
    let mut dirs: Vec<Vec3> = dirs.into_iter().map(Vec3::normalize).collect();

    for _ in 0..subdivisions {
        let mut midpoints: HashMap<(u32, u32), u32> = HashMap::new();
        let mut midpoint = |a: u32, b: u32, dirs: &mut Vec<Vec3>| -> u32 {
            *midpoints.entry((a.min(b), a.max(b))).or_insert_with(|| {
                dirs.push((dirs[a as usize] + dirs[b as usize]).normalize());
                dirs.len() as u32 - 1
            })
        };
        let mut next = Vec::with_capacity(triangles.len() * 4);
        for &[a, b, c] in &triangles {
            let ab = midpoint(a, b, &mut dirs);
            let bc = midpoint(b, c, &mut dirs);
            let ca = midpoint(c, a, &mut dirs);
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        triangles = next;
    }

    Mesh {
        positions: dirs.iter().map(|n| *n * radius).collect(),
        normals: dirs,
        triangles,
        polygon_edges: Vec::new(),
        uvs: Vec::new(),
    }
}

/// An axis-aligned cube of side `size` centred at the origin: 6 faces of 4 vertices each
/// (24 vertices, not shared between faces) with flat face normals, 12 triangles.  Each face
/// has texture coordinates over [0, 1]^2, upright seen from outside.
///
/// ```
/// use fiatlux::scene::procedural::cube;
/// let c = cube(2.0);
/// assert_eq!((c.positions.len(), c.triangles.len()), (24, 12));
/// assert!(c.validate().is_ok());
/// ```
pub fn cube(size: f32) -> Mesh {
    let h = size * 0.5;
    let axes = [Vec3::X, Vec3::Y, Vec3::Z];
    let mut mesh = Mesh::default();
    for axis in 0..3 {
        for sign in [1.0f32, -1.0] {
            let n = axes[axis] * sign;
            // u x v = n: the corners -u-v, +u-v, +u+v, -u+v run counter-clockwise around n.
            let (mut u, mut v) = (axes[(axis + 1) % 3], axes[(axis + 2) % 3]);
            if sign < 0.0 {
                std::mem::swap(&mut u, &mut v);
            }
            let base = mesh.positions.len() as u32;
            for (du, dv) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                mesh.positions.push((n + u * du + v * dv) * h);
                mesh.normals.push(n);
                // Each face carries the whole texture, upright seen from outside.
                mesh.uvs.push(Vec2::new((du + 1.0) * 0.5, (dv + 1.0) * 0.5));
            }
            // Cut along the diagonal base-(base + 2): edge 2 of the first triangle, edge 0 of
            // the second.
            mesh.triangles.push([base, base + 1, base + 2]);
            mesh.triangles.push([base, base + 2, base + 3]);
            mesh.polygon_edges.extend([0b011, 0b110]);
        }
    }
    mesh
}

/// A flat rectangle in the XZ plane (y = 0) centred at the origin, facing +Y:
/// `width` along x, `depth` along z, split into `segments` x `segments` cells (clamped to
/// 1..=[`MAX_SEGMENTS`]) of two triangles each.  Vertices are shared between cells.  Texture
/// coordinates run over [0, 1]^2: u along +x, v along -z.
///
/// ```
/// use fiatlux::scene::procedural::plane;
/// use glam::Vec3;
/// let floor = plane(10.0, 4.0, 3);
/// assert_eq!(floor.triangles.len(), 2 * 3 * 3);
/// assert!(floor.normals.iter().all(|n| *n == Vec3::Y));
/// ```
pub fn plane(width: f32, depth: f32, segments: u32) -> Mesh {
    let s = segments.clamp(1, MAX_SEGMENTS);
    let mut mesh = Mesh::default();
    for j in 0..=s {
        let z = depth * (j as f32 / s as f32 - 0.5);
        for i in 0..=s {
            let x = width * (i as f32 / s as f32 - 0.5);
            mesh.positions.push(Vec3::new(x, 0.0, z));
            mesh.normals.push(Vec3::Y);
            // u along +x, v along -z: upright seen from above with -z away from the viewer.
            mesh.uvs
                .push(Vec2::new(i as f32 / s as f32, 1.0 - j as f32 / s as f32));
        }
    }
    let index = |i: u32, j: u32| j * (s + 1) + i;
    for j in 0..s {
        for i in 0..s {
            let (a, b) = (index(i, j), index(i + 1, j));
            let (c, d) = (index(i, j + 1), index(i + 1, j + 1));
            // Seen from +Y (x right, z toward the viewer's bottom) a -> c -> b is
            // counter-clockwise: (c - a) x (b - a) = +Y.
            // The diagonal c-b is edge 1 of the first triangle, edge 0 of the second.
            mesh.triangles.push([a, c, b]);
            mesh.triangles.push([b, c, d]);
            mesh.polygon_edges.extend([0b101, 0b110]);
        }
    }
    mesh
}

/// A torus around the y axis, centred at the origin: the tube's centre line is a circle of
/// radius `major` in the XZ plane, the tube has radius `minor` (use `major > minor > 0`).
///
/// `segments` steps around the y axis, `sides` around the tube (both clamped to
/// 3..=[`MAX_SEGMENTS`]), with texture coordinates u = i / segments along the ring and
/// v = j / sides around the tube.  Both seams are repeated for their texture coordinates, at
/// exactly the same positions, so it is watertight once welded by position:
/// `(segments + 1) * (sides + 1)` vertices and `2 * segments * sides` triangles.
///
/// ```
/// use fiatlux::scene::procedural::torus;
/// let ring = torus(1.0, 0.25, 48, 16);
/// assert_eq!(ring.triangles.len(), 2 * 48 * 16);
/// assert!(ring.validate().is_ok());
/// ```
pub fn torus(major: f32, minor: f32, segments: u32, sides: u32) -> Mesh {
    let segments = segments.clamp(3, MAX_SEGMENTS);
    let sides = sides.clamp(3, MAX_SEGMENTS);
    let mut mesh = Mesh::default();
    for i in 0..=segments {
        // The seams (i = segments, j = sides) take the angles of i = 0 and j = 0 exactly, so
        // their vertices coincide with those of the first row and column.
        let (su, cu) = (TAU * (i % segments) as f32 / segments as f32).sin_cos();
        let radial = Vec3::new(cu, 0.0, su);
        for j in 0..=sides {
            let (sv, cv) = (TAU * (j % sides) as f32 / sides as f32).sin_cos();
            let n = (radial * cv + Vec3::Y * sv).normalize();
            mesh.positions.push(radial * major + n * minor);
            mesh.normals.push(n);
            mesh.uvs.push(Vec2::new(
                i as f32 / segments as f32,
                j as f32 / sides as f32,
            ));
        }
    }
    let index = |i: u32, j: u32| i * (sides + 1) + j;
    for i in 0..segments {
        for j in 0..sides {
            let a = index(i, j);
            let b = index(i + 1, j);
            let c = index(i + 1, j + 1);
            let d = index(i, j + 1);
            // Around the tube (j) then along the ring (i) is counter-clockwise from outside.
            // The diagonal c-a is edge 2 of the first triangle, edge 0 of the second.
            mesh.triangles.push([a, d, c]);
            mesh.triangles.push([a, c, b]);
            mesh.polygon_edges.extend([0b011, 0b110]);
        }
    }
    mesh
}

/// `count` independent random triangles (not sharing vertices) for stress tests.
///
/// Each is a nearly equilateral triangle with sides of about `size`, facing a random
/// direction, placed uniformly at random so that it lies inside the cube of side `extent`
/// centred at the origin.  Each vertex gets
/// its triangle's face normal, which agrees with the counter-clockwise winding.  Triangles
/// too large for the cube are all centred at the origin and stick out of it.  The same
/// `seed` always gives the same mesh.  `count` is clamped so that indices fit in `u32`;
/// `count == 0` gives an empty mesh.
///
/// ```
/// use fiatlux::scene::procedural::triangle_soup;
/// let soup = triangle_soup(1000, 42, 10.0, 0.1);
/// assert_eq!(soup.triangles.len(), 1000);
/// assert_eq!(soup.positions.len(), 3000);
/// assert_eq!(soup, triangle_soup(1000, 42, 10.0, 0.1));
/// let (lo, hi) = soup.bounds().unwrap();
/// assert!(lo.min_element() >= -5.0 && hi.max_element() <= 5.0);
/// ```
pub fn triangle_soup(count: usize, seed: u64, extent: f32, size: f32) -> Mesh {
    let count = count.min(u32::MAX as usize / 3);
    let mut rng = SplitMix64::new(seed);
    // An equilateral triangle of side `size` has circumradius size / sqrt(3).
    let circumradius = size / 3f32.sqrt();
    let half = (extent * 0.5 - circumradius).max(0.0);
    let fits = extent * 0.5 >= circumradius;
    let (lo, hi) = (Vec3::splat(-extent * 0.5), Vec3::splat(extent * 0.5));
    let mut mesh = Mesh {
        positions: Vec::with_capacity(count * 3),
        normals: Vec::with_capacity(count * 3),
        triangles: Vec::with_capacity(count),
        polygon_edges: Vec::new(),
        uvs: Vec::new(),
    };
    for t in 0..count as u32 {
        let centre = Vec3::new(
            rng.range_f32(-half, half),
            rng.range_f32(-half, half),
            rng.range_f32(-half, half),
        );
        // Uniform direction: z uniform in [-1, 1], azimuth uniform.
        let z = rng.range_f32(-1.0, 1.0);
        let (sp, cp) = rng.range_f32(0.0, TAU).sin_cos();
        let r = (1.0 - z * z).max(0.0).sqrt();
        let n = Vec3::new(r * cp, r * sp, z).normalize();
        let u = n.any_orthonormal_vector();
        let v = n.cross(u);
        // Corners at increasing angles around n (u x v = n), so the winding is
        // counter-clockwise seen from the n side; the jitter of at most 30 degrees keeps
        // every corner angle well away from 0 and 180 degrees.
        let start = rng.range_f32(0.0, TAU);
        for k in 0..3 {
            let angle = start + k as f32 * TAU / 3.0 + rng.range_f32(-PI / 6.0, PI / 6.0);
            let (s, c) = angle.sin_cos();
            let offset = (u * c + v * s) * circumradius;
            let p = centre + offset;
            // Rounding can push a corner an ulp outside the cube; clamping moves it back
            // without changing the shape (and is skipped where the triangle cannot fit).
            mesh.positions.push(if fits { p.clamp(lo, hi) } else { p });
            mesh.normals.push(n);
        }
        mesh.triangles.push([3 * t, 3 * t + 1, 3 * t + 2]);
    }
    mesh
}

/// The splitmix64 generator (Steele, Lea and Flood, 2014): a deterministic pseudo-random
/// sequence from a 64-bit seed, tiny and fast, good enough for procedural meshes such as
/// [`triangle_soup`] and for seeded test input (no `rand` dependency; reproducibility
/// matters more here than statistical quality).  The same seed always gives the same
/// sequence, on every platform.
///
/// ```
/// use fiatlux::scene::procedural::SplitMix64;
/// let mut rng = SplitMix64::new(0);
/// assert_eq!(rng.next_u64(), 0xE220_A839_7B1D_CDAF);
/// let x = rng.range(-1.0, 1.0);
/// assert!((-1.0..1.0).contains(&x));
/// assert!(rng.below(6) < 6);
/// assert_eq!(SplitMix64::new(7).pick(&["a", "b"]), SplitMix64::new(7).pick(&["a", "b"]));
/// ```
#[derive(Clone, Debug)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator whose sequence is fixed by `seed`.
    pub const fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [lo, hi) as f32: the top 24 bits give every f32 step in [0, 1) equal weight.
    pub fn range_f32(&mut self, lo: f32, hi: f32) -> f32 {
        let unit = (self.next_u64() >> 40) as f32 / (1u64 << 24) as f32;
        lo + (hi - lo) * unit
    }

    /// Uniform in [0, 1) as f64, from the top 53 bits.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [lo, hi) as f64.
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// Uniform in 0..n (n > 0), by a modulo: its bias is negligible for small `n`.
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }

    /// True with probability `p`.
    pub fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }

    /// One of `items` (not empty), uniformly.
    pub fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashSet;

    /// Every directed edge appears once and its reverse once: each undirected edge is shared
    /// by exactly two triangles that traverse it in opposite directions.
    fn assert_watertight(mesh: &Mesh) {
        let mesh = &welded(mesh);
        let mut directed: HashMap<(u32, u32), usize> = HashMap::new();
        for &[a, b, c] in &mesh.triangles {
            assert!(
                a != b && b != c && a != c,
                "degenerate triangle {a} {b} {c}"
            );
            for e in [(a, b), (b, c), (c, a)] {
                *directed.entry(e).or_default() += 1;
            }
        }
        for (&(a, b), &n) in &directed {
            assert_eq!(n, 1, "edge {a}->{b} used {n} times in the same direction");
            assert_eq!(
                directed.get(&(b, a)),
                Some(&1),
                "edge {a}-{b} has no opposite twin"
            );
        }
        // Every vertex is used.
        let mut used = vec![false; mesh.positions.len()];
        mesh.triangles
            .iter()
            .flatten()
            .for_each(|&i| used[i as usize] = true);
        assert!(used.iter().all(|&u| u), "unused vertex");
    }

    /// Unit normals pointing away from `centre(p)` (the cosine of the angle between them at
    /// least `min_cos`), and windings that agree with them.
    fn assert_outward(mesh: &Mesh, centre: impl Fn(Vec3) -> Vec3, min_cos: f32) {
        mesh.validate().unwrap();
        for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
            assert!((n.length() - 1.0).abs() < 1e-5, "{n}");
            let out = (*p - centre(*p)).normalize();
            assert!(
                n.dot(out) >= min_cos,
                "normal {n} at {p} does not point outward"
            );
        }
        assert_winding_agrees(mesh);
    }

    fn assert_winding_agrees(mesh: &Mesh) {
        for tri in &mesh.triangles {
            let [p0, p1, p2] = tri.map(|i| mesh.positions[i as usize]);
            let face = (p1 - p0).cross(p2 - p0).normalize();
            for &i in tri {
                let n = mesh.normals[i as usize];
                assert!(
                    face.dot(n) > 0.0,
                    "triangle {tri:?}: face {face} vs normal {n}"
                );
            }
        }
    }

    /// Signed volume by the divergence theorem: positive iff the surface is outward-facing.
    fn signed_volume(mesh: &Mesh) -> f64 {
        mesh.triangles
            .iter()
            .map(|tri| {
                let [a, b, c] = tri.map(|i| mesh.positions[i as usize].as_dvec3());
                a.dot(b.cross(c)) / 6.0
            })
            .sum()
    }

    /// `mesh` with the vertices at equal positions merged into one (the first), the others
    /// removed: what is left of seams repeated for their texture coordinates.
    fn welded(mesh: &Mesh) -> Mesh {
        let mut first: HashMap<[u32; 3], u32> = HashMap::new();
        let mut kept = Mesh::default();
        let remap: Vec<u32> = mesh
            .positions
            .iter()
            .zip(&mesh.normals)
            .map(|(p, n)| {
                *first
                    .entry(p.to_array().map(f32::to_bits))
                    .or_insert_with(|| {
                        kept.positions.push(*p);
                        kept.normals.push(*n);
                        kept.positions.len() as u32 - 1
                    })
            })
            .collect();
        kept.triangles = mesh
            .triangles
            .iter()
            .map(|t| t.map(|i| remap[i as usize]))
            .collect();
        kept.polygon_edges = mesh.polygon_edges.clone();
        kept
    }

    #[test]
    fn seams_repeat_positions_with_their_texture_coordinates() {
        for mesh in [
            uv_sphere(1.0, 12, 6),
            torus(1.0, 0.3, 10, 7),
            plane(2.0, 2.0, 3),
            cube(1.0),
        ] {
            assert_eq!(mesh.uvs.len(), mesh.positions.len());
            assert!(mesh.validate().is_ok());
            assert!(mesh
                .uvs
                .iter()
                .all(|uv| (0.0..=1.0).contains(&uv.x) && (0.0..=1.0).contains(&uv.y)));
        }
        for mesh in [uv_sphere(1.0, 12, 6), torus(1.0, 0.3, 10, 7)] {
            // No triangle spans the seam: its u range stays below half the texture.
            for t in &mesh.triangles {
                let u = t.map(|i| mesh.uvs[i as usize].x);
                let span = u.iter().cloned().fold(f32::MIN, f32::max)
                    - u.iter().cloned().fold(f32::MAX, f32::min);
                assert!(span < 0.5, "triangle {t:?} has u {u:?}");
            }
        }
        assert!(icosphere(1.0, 1).uvs.is_empty());
    }

    #[test]
    fn uv_sphere_is_watertight_and_outward() {
        for (segments, rings) in [(3, 2), (4, 3), (32, 16), (7, 5)] {
            let s = uv_sphere(2.0, segments, rings);
            assert_eq!(
                s.positions.len() as u32,
                (segments + 1) * (rings - 1) + 2 * segments
            );
            assert_eq!(s.triangles.len() as u32, 2 * segments * (rings - 1));
            assert_watertight(&s);
            assert_outward(&s, |_| Vec3::ZERO, 0.9999);
            for p in &s.positions {
                assert!((p.length() - 2.0).abs() < 1e-5);
            }
            assert!(signed_volume(&s) > 0.0);
        }
        let fine = uv_sphere(1.0, 128, 64);
        let v = signed_volume(&fine);
        assert!((v - 4.0 / 3.0 * std::f64::consts::PI).abs() < 0.01, "{v}");
        // Counts are clamped, not trusted.
        assert_eq!(uv_sphere(1.0, 0, 0).triangles.len(), 6);
    }

    #[test]
    fn icosphere_is_watertight_and_outward() {
        for sub in 0..4 {
            let s = icosphere(0.75, sub);
            assert_eq!(s.triangles.len(), 20 * 4usize.pow(sub));
            assert_eq!(s.positions.len(), 10 * 4usize.pow(sub) + 2);
            assert_watertight(&s);
            assert_outward(&s, |_| Vec3::ZERO, 0.9999);
            assert!(signed_volume(&s) > 0.0);
        }
        let v = signed_volume(&icosphere(1.0, 5));
        assert!((v - 4.0 / 3.0 * std::f64::consts::PI).abs() < 0.01, "{v}");
    }

    #[test]
    fn torus_is_watertight_and_outward() {
        let (major, minor) = (1.5f32, 0.4f32);
        for (segments, sides) in [(3, 3), (24, 12), (64, 5)] {
            let t = torus(major, minor, segments, sides);
            assert_eq!(t.positions.len() as u32, (segments + 1) * (sides + 1));
            assert_watertight(&t);
            // Outward from the point of the tube's centre circle nearest to the vertex.
            assert_outward(&t, |p| Vec3::new(p.x, 0.0, p.z).normalize() * major, 0.9999);
            assert!(signed_volume(&t) > 0.0);
        }
        let v = signed_volume(&torus(major, minor, 256, 128));
        let exact = 2.0 * std::f64::consts::PI.powi(2) * major as f64 * (minor as f64).powi(2);
        assert!((v - exact).abs() / exact < 1e-3, "{v} vs {exact}");
    }

    #[test]
    fn cube_has_flat_outward_faces() {
        let c = cube(3.0);
        assert_eq!(c.positions.len(), 24);
        assert_eq!(c.triangles.len(), 12);
        // Corners are sqrt(3) times as far from the centre as face centres.
        assert_outward(&c, |_| Vec3::ZERO, 1.0 / 3f32.sqrt() - 1e-6);
        for tri in &c.triangles {
            let n = c.normals[tri[0] as usize];
            // Flat: all three normals equal the face's axis, every corner lies on that face.
            for &i in tri {
                assert_eq!(c.normals[i as usize], n);
                assert_eq!(c.positions[i as usize].dot(n), 1.5);
            }
            assert_eq!(n.abs().max_element(), 1.0);
        }
        assert!((signed_volume(&c) - 27.0).abs() < 1e-9);
        // Closed up to the unwelded corners: welding by position leaves a watertight mesh.
        let mut welded = c.clone();
        let mut first: HashMap<[u32; 3], u32> = HashMap::new();
        let remap: Vec<u32> = c
            .positions
            .iter()
            .enumerate()
            .map(|(i, p)| {
                *first
                    .entry(p.to_array().map(f32::to_bits))
                    .or_insert(i as u32)
            })
            .collect();
        welded
            .triangles
            .iter_mut()
            .flatten()
            .for_each(|i| *i = remap[*i as usize]);
        let mut directed: HashMap<(u32, u32), usize> = HashMap::new();
        for &[a, b, c] in &welded.triangles {
            for e in [(a, b), (b, c), (c, a)] {
                *directed.entry(e).or_default() += 1;
            }
        }
        assert!(directed
            .iter()
            .all(|(&(a, b), &n)| n == 1 && directed.get(&(b, a)) == Some(&1)));
    }

    #[test]
    fn plane_faces_up() {
        for s in [1, 4] {
            let p = plane(4.0, 2.0, s);
            assert_eq!(p.positions.len() as u32, (s + 1) * (s + 1));
            assert_eq!(p.triangles.len() as u32, 2 * s * s);
            p.validate().unwrap();
            assert_winding_agrees(&p);
            assert!(p.normals.iter().all(|n| *n == Vec3::Y));
            assert_eq!(
                p.bounds(),
                Some((Vec3::new(-2.0, 0.0, -1.0), Vec3::new(2.0, 0.0, 1.0)))
            );
            let area: f32 = p
                .triangles
                .iter()
                .map(|t| {
                    let [a, b, c] = t.map(|i| p.positions[i as usize]);
                    (b - a).cross(c - a).y * 0.5
                })
                .sum();
            assert!((area - 8.0).abs() < 1e-5, "{area}");
        }
    }

    /// The set bits of all polygon edge flags.
    fn polygon_edge_bits(mesh: &Mesh) -> u32 {
        (0..mesh.triangles.len())
            .map(|i| mesh.polygon_edge_flags(i).count_ones())
            .sum()
    }

    /// The undirected edges a wireframe of `mesh` draws.
    fn wire_edges(mesh: &Mesh) -> HashSet<(u32, u32)> {
        let mut edges = HashSet::new();
        for (i, t) in mesh.triangles.iter().enumerate() {
            for k in 0..3 {
                if mesh.polygon_edge_flags(i) & (1 << k) != 0 {
                    let (a, b) = (t[k], t[(k + 1) % 3]);
                    edges.insert((a.min(b), a.max(b)));
                }
            }
        }
        edges
    }

    /// Triangles `first..` come in pairs, each a quad cut along a diagonal: the one edge the
    /// two triangles share is the diagonal, unflagged in both, and every other edge is a
    /// polygon edge.
    fn assert_quad_pairs(mesh: &Mesh, first: usize, pairs: usize) {
        for q in 0..pairs {
            let (i, j) = (first + 2 * q, first + 2 * q + 1);
            let edge = |t: usize, k: usize| {
                let tri = mesh.triangles[t];
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                (a.min(b), a.max(b))
            };
            for (t, other) in [(i, j), (j, i)] {
                let flags = mesh.polygon_edge_flags(t);
                for k in 0..3 {
                    let shared = (0..3).any(|m| edge(other, m) == edge(t, k));
                    assert_eq!(
                        flags & (1 << k) == 0,
                        shared,
                        "triangle {t} edge {k}: flags {flags:#05b}"
                    );
                }
            }
        }
    }

    #[test]
    fn quad_meshes_flag_their_diagonals() {
        let c = cube(2.0);
        assert_eq!(c.polygon_edges.len(), c.triangles.len());
        assert_eq!(polygon_edge_bits(&c), 6 * 4);
        assert_quad_pairs(&c, 0, 6);
        // Every wireframe edge is a cube edge, of length 2, never a face diagonal.
        for (a, b) in wire_edges(&c) {
            let d = c.positions[a as usize].distance(c.positions[b as usize]);
            assert!((d - 2.0).abs() < 1e-6, "{a}-{b}: {d}");
        }
        assert_eq!(wire_edges(&c).len(), 24);

        for s in [1, 3] {
            let p = plane(4.0, 2.0, s);
            assert_eq!(p.polygon_edges.len(), p.triangles.len());
            assert_eq!(polygon_edge_bits(&p), 4 * s * s);
            assert_quad_pairs(&p, 0, (s * s) as usize);
            // The grid lines: s + 1 rows and columns of s edges each.
            assert_eq!(wire_edges(&p).len() as u32, 2 * s * (s + 1));
            for (a, b) in wire_edges(&p) {
                let d = p.positions[b as usize] - p.positions[a as usize];
                assert!(d.x == 0.0 || d.z == 0.0, "{a}-{b} is not a grid line");
            }
        }

        for (segments, sides) in [(3, 3), (24, 12)] {
            let t = torus(1.5, 0.4, segments, sides);
            assert_eq!(t.polygon_edges.len(), t.triangles.len());
            assert_eq!(polygon_edge_bits(&t), 4 * segments * sides);
            assert_quad_pairs(&t, 0, (segments * sides) as usize);
            // Around the ring and around the tube, one edge each per vertex.
            assert_eq!(wire_edges(&welded(&t)).len() as u32, 2 * segments * sides);
        }

        for (segments, rings) in [(3, 2), (4, 3), (32, 16)] {
            let s = uv_sphere(1.0, segments, rings);
            assert_eq!(s.polygon_edges.len(), s.triangles.len());
            // Caps of true triangles, quads between the rings.
            let (caps, quads) = (2 * segments, segments * (rings - 2));
            assert_eq!(polygon_edge_bits(&s), 3 * caps + 4 * quads);
            assert!(s.polygon_edges[..segments as usize]
                .iter()
                .chain(&s.polygon_edges[(segments + 2 * quads) as usize..])
                .all(|&f| f == 0b111));
            assert_quad_pairs(&s, segments as usize, quads as usize);
            // `rings` edges along each meridian, `segments` around each of the inner rings.
            assert_eq!(
                wire_edges(&welded(&s)).len() as u32,
                segments * rings + segments * (rings - 1)
            );
        }
    }

    #[test]
    fn triangle_meshes_have_no_polygon_edge_flags() {
        assert!(icosphere(1.0, 2).polygon_edges.is_empty());
        let soup = triangle_soup(10, 3, 1.0, 0.1);
        assert!(soup.polygon_edges.is_empty());
        assert_eq!(polygon_edge_bits(&soup), 3 * 10);
    }

    #[test]
    fn triangle_soup_is_deterministic_and_well_formed() {
        let (extent, size) = (4.0, 0.2);
        let soup = triangle_soup(5000, 7, extent, size);
        assert_eq!(soup.triangles.len(), 5000);
        assert_eq!(soup.positions.len(), 15000);
        soup.validate().unwrap();
        assert_winding_agrees(&soup);
        assert_eq!(soup, triangle_soup(5000, 7, extent, size));
        assert_ne!(soup, triangle_soup(5000, 8, extent, size));
        for tri in &soup.triangles {
            let [a, b, c] = tri.map(|i| soup.positions[i as usize]);
            for (p, q) in [(a, b), (b, c), (c, a)] {
                let side = p.distance(q);
                assert!(side > 0.5 * size && side < 1.2 * size, "side {side}");
            }
            let face = (b - a).cross(c - a).normalize();
            assert!(face.dot(soup.normals[tri[0] as usize]) > 0.9999);
        }
        let (lo, hi) = soup.bounds().unwrap();
        assert!(lo.min_element() >= -extent / 2.0 && hi.max_element() <= extent / 2.0);
        // Spread over the whole cube, not clumped.
        assert!(lo.min_element() < -0.9 * extent / 2.0 && hi.max_element() > 0.9 * extent / 2.0);
        // Directions are spread too: the mean normal is near zero.
        let mean = soup.normals.iter().sum::<Vec3>() / soup.normals.len() as f32;
        assert!(mean.length() < 0.05, "{mean}");
        assert!(triangle_soup(0, 1, 1.0, 1.0).triangles.is_empty());
        // Triangles larger than the cube sit at its centre and keep their shape.
        let big = triangle_soup(10, 1, 0.1, 1.0);
        big.validate().unwrap();
        assert_winding_agrees(&big);
    }

    /// The soup is pinned bit for bit: scenes, benchmarks and tests built from it (and their
    /// images) depend on its exact vertices, so its generator must never change its sequence.
    #[test]
    fn triangle_soup_is_pinned() {
        let soup = triangle_soup(1000, 42, 10.0, 0.1);
        // FNV-1a over the bits of every position and normal.
        let mut hash = 0xcbf2_9ce4_8422_2325u64;
        for v in soup.positions.iter().chain(&soup.normals) {
            for c in v.to_array() {
                hash = (hash ^ c.to_bits() as u64).wrapping_mul(0x0100_0000_01b3);
            }
        }
        assert_eq!(hash, 0xf569_39c2_d145_b157, "{hash:#x}");
    }
}
