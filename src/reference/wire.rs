//! The reference's wireframe: distances from pixel centres to the projected polygon edges of
//! the input triangles, in f64, and the line colour blended by the weight
//! `clamp(width / 2 + 0.5 - d, 0, 1)` of [`crate::scene::Wireframe`].
//!
//! The GPU gets its distances from its interpolation planes; this module derives them
//! independently, from the clip positions: the projected edge through clip vertices a and b
//! is the line `h_a x h_b` of their homogeneous pixel coordinates
//! `h = ((x + w) W / 2, (y + w) H / 2, w)`, which holds even when a vertex lies behind the eye.

use crate::scene::Scene;
use glam::DVec3;

/// A scene's wireframe, prepared for one resolution.
pub(super) struct Wire {
    /// Line colour.
    color: DVec3,
    /// width / 2 + 0.5: the distance at which the weight reaches 0.
    reach: f64,
    /// Background colour, the surface colour of a wireframe drawn alone.
    pub background: [f64; 3],
    /// Lines alone, surfaces unshaded.
    pub alone: bool,
    /// Polygon-edge bits per input triangle, in id order.
    edges: Vec<u8>,
    /// Half the viewport (W / 2, H / 2).
    half: [f64; 2],
}

impl Wire {
    /// The wireframe of `scene`, or `None` when it draws none.
    pub fn new(scene: &Scene, width: u32, height: u32) -> Option<Wire> {
        let w = scene.wireframe?;
        let edges = scene
            .objects
            .iter()
            .flat_map(|o| (0..o.mesh.triangles.len()).map(|t| o.mesh.polygon_edge_flags(t)))
            .collect();
        Some(Wire {
            color: w.color.as_dvec3(),
            reach: w.width as f64 / 2.0 + 0.5,
            background: scene.background.truncate().as_dvec3().to_array(),
            alone: w.alone,
            edges,
            half: [width as f64 / 2.0, height as f64 / 2.0],
        })
    }

    /// Distance in pixels from the image point (sx, sy) (the centre of pixel (x, y) is
    /// (x + 0.5, y + 0.5)) to the nearest polygon edge of input triangle `t` with clip
    /// positions `clip`; infinite when it has none.
    pub fn distance(&self, t: u32, clip: [[f32; 4]; 3], sx: f64, sy: f64) -> f64 {
        let h = clip.map(|[cx, cy, _, cw]| {
            let (cx, cy, cw) = (cx as f64, cy as f64, cw as f64);
            DVec3::new((cx + cw) * self.half[0], (cy + cw) * self.half[1], cw)
        });
        let p = DVec3::new(sx, sy, 1.0);
        let bits = self.edges[t as usize];
        (0..3)
            .filter(|k| bits & (1 << k) != 0)
            .filter_map(|k| {
                let line = h[k].cross(h[(k + 1) % 3]);
                let norm = line.x.hypot(line.y);
                // An edge through the eye projects to no line (only edge-on triangles).
                (norm > 0.0).then(|| line.dot(p).abs() / norm)
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// `base` (each channel in [0, 1]) with the line colour blended in at distance `d`.
    pub fn blend(&self, base: [f64; 3], d: f64) -> [f64; 3] {
        let a = (self.reach - d).clamp(0.0, 1.0);
        let c = self.color.to_array();
        [0, 1, 2].map(|i| (base[i] + (c[i] - base[i]) * a).clamp(0.0, 1.0))
    }
}
