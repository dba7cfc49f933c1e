//! The work the compute path skips because it cannot change the image, each behind a switch so
//! that the benchmark can turn it off and show what it saves (the ablation), and check that the
//! image does not change.

/// The micro-triangle path ([`Skips::micro_triangles`]) is specialised in when a view has at
/// least one input triangle per this many pixels: measured on lavapipe at 1920x1080 (docs/
/// performance.md), it pays from about 1 M triangles and costs ~5% at 69 k.
pub const MICRO_PIXELS_PER_TRIANGLE: u64 = 4;

/// Which skips are on.  [`Skips::DEFAULT`] (every skip but the small-triangle path) is the
/// renderer's default; turning one off makes the renderer do that work anyway and throw its
/// result away as late as possible, so that the image stays byte-identical and only the time
/// changes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Skips {
    /// Whole objects whose bounding sphere lies outside the view frustum are not dispatched.
    /// Off: their vertices and triangles run through vertex and setup like any other.
    pub mesh_frustum: bool,
    /// Back faces of one-sided materials are culled in setup.  Off: they are binned and
    /// filled, and fill discards them instead of writing depth.
    pub backface: bool,
    /// Triangles entirely beyond one side of the view frustum are culled before clipping.
    /// Off: they are clipped against the guard band and dropped afterwards.
    pub triangle_frustum: bool,
    /// Zero-area triangles and triangles covering no pixel centre are culled in setup.  Off:
    /// they are binned and filled, and fill discards them.
    pub degenerate: bool,
    /// Shade runs only on tiles that some triangle touches.  Off: on every tile.
    pub empty_tiles: bool,
    /// Triangles within one tile take the small-triangle path: no bin entry, binning lists them
    /// and fill reads them from that list.  Off: they are binned like the others.  Off by
    /// default: on lavapipe it does not pay, since fill loses more time than binning saves
    /// (bin entries sorted by tile keep fill's depth atomics local; the list is in mesh order).
    pub small_triangles: bool,
    /// In dense views (at least one input triangle per `MICRO_PIXELS_PER_TRIANGLE` pixels,
    /// one sample per pixel), setup fills triangles of at most 2x2 pixels itself: no raster
    /// triangle, bin entry or fill invocation.  Off: they take the binned path like the others.
    /// Sparser views never take it: the path's code runs (masked) for every triangle on
    /// lavapipe, where it pays only if most triangles take it.
    pub micro_triangles: bool,
    /// Fill takes a tile that a triangle covers entirely without solving each row's span.
    /// Off: every row's span is solved from the edge functions.
    pub covered_tiles: bool,
    /// Shaders are specialised to the scene (light kinds present, specular, attenuation,
    /// shading models, wireframe), compiling out the rest.  Off: one general variant.
    pub specialization: bool,
    /// Geometry (vertices, triangles, edges) is uploaded once and reused while the scene's
    /// meshes do not change.  Off: it is uploaded every frame.
    pub geometry_cache: bool,
    /// A light's shadow maps are kept and reused while the light and the casting geometry do
    /// not change.  Off: they are rendered again every frame.
    pub shadow_cache: bool,
    /// A shadow map whose view misses the scene's bounds (a cube face looking away from every
    /// caster) is not rendered.  Off: it is rendered (and comes out empty).
    pub shadow_faces: bool,
}

impl Skips {
    /// The renderer's default: every skip that pays on the devices measured, i.e. all but
    /// `small_triangles`.
    pub const DEFAULT: Skips = Skips {
        small_triangles: false,
        ..Skips::ALL
    };

    /// Every skip on.
    pub const ALL: Skips = Skips {
        mesh_frustum: true,
        backface: true,
        triangle_frustum: true,
        degenerate: true,
        empty_tiles: true,
        small_triangles: true,
        micro_triangles: true,
        covered_tiles: true,
        specialization: true,
        geometry_cache: true,
        shadow_cache: true,
        shadow_faces: true,
    };

    /// Every skip off.
    pub const NONE: Skips = Skips {
        mesh_frustum: false,
        backface: false,
        triangle_frustum: false,
        degenerate: false,
        empty_tiles: false,
        small_triangles: false,
        micro_triangles: false,
        covered_tiles: false,
        specialization: false,
        geometry_cache: false,
        shadow_cache: false,
        shadow_faces: false,
    };

    /// [`Skips::ALL`] with one skip off, for each skip in turn, with the skip's name.
    ///
    /// ```
    /// use fiatlux::gpu::Skips;
    /// let each = Skips::each_off();
    /// assert_eq!(each.len(), 12);
    /// assert!(each.iter().all(|(_, s)| *s != Skips::ALL));
    /// ```
    pub fn each_off() -> Vec<(&'static str, Skips)> {
        let all = Skips::ALL;
        vec![
            (
                "mesh frustum",
                Skips {
                    mesh_frustum: false,
                    ..all
                },
            ),
            (
                "back faces",
                Skips {
                    backface: false,
                    ..all
                },
            ),
            (
                "triangle frustum",
                Skips {
                    triangle_frustum: false,
                    ..all
                },
            ),
            (
                "degenerate",
                Skips {
                    degenerate: false,
                    ..all
                },
            ),
            (
                "empty tiles",
                Skips {
                    empty_tiles: false,
                    ..all
                },
            ),
            (
                "small triangles",
                Skips {
                    small_triangles: false,
                    ..all
                },
            ),
            (
                "micro triangles",
                Skips {
                    micro_triangles: false,
                    ..all
                },
            ),
            (
                "covered tiles",
                Skips {
                    covered_tiles: false,
                    ..all
                },
            ),
            (
                "specialization",
                Skips {
                    specialization: false,
                    ..all
                },
            ),
            (
                "geometry cache",
                Skips {
                    geometry_cache: false,
                    ..all
                },
            ),
            (
                "shadow cache",
                Skips {
                    shadow_cache: false,
                    ..all
                },
            ),
            (
                "shadow faces",
                Skips {
                    shadow_faces: false,
                    ..all
                },
            ),
        ]
    }
}

impl Default for Skips {
    fn default() -> Self {
        Skips::DEFAULT
    }
}
