//! A small bounding-volume hierarchy over the scene's world-space triangles, in f64, for exact
//! ray-cast shadows: the third opinion beside the two shadow-map implementations, which
//! measures the error of the method rather than of either implementation.
//!
//! Built top-down: each node's triangles are split at the median centroid along the longest
//! axis of their centroids' box, down to [`LEAF`] triangles.  Queries are any-hit: the first
//! triangle found between the ray's ends ends the walk.

use glam::DVec3;

/// Most triangles in a leaf.
const LEAF: usize = 4;

#[derive(Clone, Copy, Debug)]
struct Node {
    lo: DVec3,
    hi: DVec3,
    /// Leaf: first triangle in `order` and count; inner: left child index and 0 (the right
    /// child follows the left's subtree, at `right`).
    first: usize,
    count: usize,
    right: usize,
}

/// Triangles and the hierarchy over them.
pub(super) struct Bvh {
    tris: Vec<[DVec3; 3]>,
    order: Vec<usize>,
    nodes: Vec<Node>,
}

impl Bvh {
    /// Builds the hierarchy over `tris` (world space).
    pub(super) fn new(tris: Vec<[DVec3; 3]>) -> Self {
        let mut b = Bvh {
            order: (0..tris.len()).collect(),
            tris,
            nodes: Vec::new(),
        };
        if !b.tris.is_empty() {
            b.build(0, b.tris.len());
        }
        b
    }

    fn bounds(&self, range: &[usize]) -> (DVec3, DVec3) {
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for &t in range {
            for p in self.tris[t] {
                lo = lo.min(p);
                hi = hi.max(p);
            }
        }
        (lo, hi)
    }

    /// Builds the subtree over order[first..first + count]; returns its node index.
    fn build(&mut self, first: usize, count: usize) -> usize {
        let (lo, hi) = self.bounds(&self.order[first..first + count]);
        let index = self.nodes.len();
        self.nodes.push(Node {
            lo,
            hi,
            first,
            count,
            right: 0,
        });
        if count <= LEAF {
            return index;
        }
        let centroid = |t: usize| (self.tris[t][0] + self.tris[t][1] + self.tris[t][2]) / 3.0;
        let (mut clo, mut chi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for &t in &self.order[first..first + count] {
            clo = clo.min(centroid(t));
            chi = chi.max(centroid(t));
        }
        let e = chi - clo;
        let axis = if e.x >= e.y && e.x >= e.z {
            0
        } else if e.y >= e.z {
            1
        } else {
            2
        };
        let tris = &self.tris;
        let key = |t: usize| ((tris[t][0] + tris[t][1] + tris[t][2]) / 3.0)[axis];
        let half = count / 2;
        self.order[first..first + count]
            .select_nth_unstable_by(half, |&a, &b| key(a).total_cmp(&key(b)));
        self.build(first, half);
        let right = self.build(first + half, count - half);
        let node = &mut self.nodes[index];
        node.count = 0;
        node.first = index + 1;
        node.right = right;
        index
    }

    /// Whether some triangle crosses the segment `origin + t dir`, t in (t_min, t_max).
    pub(super) fn occluded(&self, origin: DVec3, dir: DVec3, t_min: f64, t_max: f64) -> bool {
        if self.nodes.is_empty() {
            return false;
        }
        let inv = dir.recip();
        let mut stack = vec![0usize];
        while let Some(n) = stack.pop() {
            let node = self.nodes[n];
            if !slab(node.lo, node.hi, origin, inv, t_min, t_max) {
                continue;
            }
            if node.count == 0 {
                stack.push(node.first);
                stack.push(node.right);
                continue;
            }
            for &t in &self.order[node.first..node.first + node.count] {
                if let Some(h) = hit(&self.tris[t], origin, dir) {
                    if h > t_min && h < t_max {
                        return true;
                    }
                }
            }
        }
        false
    }
}

/// Whether the ray meets the box within (t_min, t_max) (slab test; `inv` = 1 / dir, where
/// infinities stand for zero components).
fn slab(lo: DVec3, hi: DVec3, o: DVec3, inv: DVec3, t_min: f64, t_max: f64) -> bool {
    let (mut t0, mut t1) = (t_min, t_max);
    for k in 0..3 {
        let a = (lo[k] - o[k]) * inv[k];
        let b = (hi[k] - o[k]) * inv[k];
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        // NaN (0 * inf: the origin on a slab plane of a zero component) keeps the interval.
        if a > t0 {
            t0 = a;
        }
        if b < t1 {
            t1 = b;
        }
        if t0 > t1 {
            return false;
        }
    }
    true
}

/// Ray parameter t where `o + t d` crosses triangle `p` inside it or on its edges
/// (Moller-Trumbore); `None` when parallel or outside.
fn hit(p: &[DVec3; 3], o: DVec3, d: DVec3) -> Option<f64> {
    let e1 = p[1] - p[0];
    let e2 = p[2] - p[0];
    let pv = d.cross(e2);
    let det = e1.dot(pv);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let tv = o - p[0];
    let u = tv.dot(pv) / det;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let qv = tv.cross(e1);
    let v = d.dot(qv) / det;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    Some(e2.dot(qv) / det)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_exactly_the_triangles_between_the_ends() {
        // A grid of small triangles in the z = 0 plane, x and y in [0, 10).
        let mut tris = Vec::new();
        for i in 0..10 {
            for j in 0..10 {
                let o = DVec3::new(i as f64, j as f64, 0.0);
                tris.push([o, o + DVec3::X, o + DVec3::Y]);
            }
        }
        let bvh = Bvh::new(tris);
        let down = DVec3::new(0.0, 0.0, -1.0);
        assert!(bvh.occluded(DVec3::new(3.2, 4.2, 1.0), down, 0.0, 2.0));
        // Stops short of the plane.
        assert!(!bvh.occluded(DVec3::new(3.2, 4.2, 1.0), down, 0.0, 0.5));
        // The upper half of each unit square is not covered.
        assert!(!bvh.occluded(DVec3::new(3.8, 4.8, 1.0), down, 0.0, 2.0));
        // Outside the grid.
        assert!(!bvh.occluded(DVec3::new(-0.5, 4.2, 1.0), down, 0.0, 2.0));
    }
}
