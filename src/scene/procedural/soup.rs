//! Random triangle soup for stress tests, and the seeded generator behind it.

use crate::scene::Mesh;
use glam::Vec3;
use std::f32::consts::{PI, TAU};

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
    use crate::scene::procedural::tests::assert_winding_agrees;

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
