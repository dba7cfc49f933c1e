//! Chunks: the sets of triangles whose per-frame data is on the device at one time, and the
//! vertex windows of blocks of triangles that let a chunk transform only the vertices it uses.

use super::geometry::Geometry;
use crate::abi::*;

/// Triangles per block: the unit in which an object too large for one chunk is split.  Each
/// block records the range of vertices its triangles use, so that a chunk transforms only the
/// vertices it needs (meshes list their triangles with good locality, so the windows are small).
pub(crate) const CHUNK_BLOCK: u32 = 1 << 15;

/// The vertices (mesh-local indices, inclusive ranges) that a block of triangles uses: one
/// range, or two where the block closes a seam (a torus's last ring of triangles uses its first
/// and its last vertices, and nothing between).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Window {
    pub(crate) low: [u32; 2],
    pub(crate) high: Option<[u32; 2]>,
}

impl Window {
    /// The window of `block`'s vertex indices.  A wide range is split at its largest gap, found
    /// on a grid of 4096 cells, so the two ranges cover every index used.
    pub(crate) fn of(block: &[[u32; 3]]) -> Window {
        let flat = || block.iter().flatten().copied();
        let lo = flat().min().unwrap_or(0);
        let hi = flat().max().unwrap_or(0);
        let range = hi - lo + 1;
        // Dense enough already: a closed mesh has about half a vertex per triangle.
        if range as usize <= 2 * block.len() {
            return Window {
                low: [lo, hi],
                high: None,
            };
        }
        const CELLS: u32 = 4096;
        let size = range.div_ceil(CELLS);
        let mut used = vec![false; CELLS as usize];
        for k in flat() {
            used[((k - lo) / size) as usize] = true;
        }
        // The longest run of unused cells.
        let (mut best, mut run_start, mut best_start) = (0u32, 0u32, 0u32);
        for (c, &u) in used.iter().enumerate() {
            let c = c as u32;
            if u {
                run_start = c + 1;
            } else if c + 1 - run_start > best {
                best = c + 1 - run_start;
                best_start = run_start;
            }
        }
        if best as u64 * size as u64 * 2 < range as u64 {
            return Window {
                low: [lo, hi],
                high: None,
            };
        }
        Window {
            low: [lo, lo + best_start * size - 1],
            high: Some([lo + (best_start + best) * size, hi]),
        }
    }

    pub(crate) fn vertices(&self) -> u32 {
        let n = |[a, b]: [u32; 2]| b - a + 1;
        n(self.low) + self.high.map_or(0, n)
    }
}

/// Objects with fewer vertices than this that own their stored vertices are merged into one
/// segment with their neighbours (each vertex names its object); larger ones are a segment
/// of their own.  A segment costs a dispatch of vertex and of setup (a few microseconds on
/// lavapipe), a merged one per-lane loads of each vertex's object (about 80 ns a vertex
/// more there): at 4096 vertices the dispatch is the smaller cost.
const MERGE_VERTICES: u32 = 4096;

/// A piece of the scene that vertex and setup process in one dispatch each (see StagePush):
/// a run of objects, an instance, or the part of an object that lies in one chunk.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Segment {
    /// OBJECT_OF_VERTEX for a run of objects that own their stored vertices, else the object.
    pub(crate) object: u32,
    /// The chunk slot of its first vertex, the first stored vertex, and how many.
    pub(crate) vertex_slot: u32,
    pub(crate) vertex_source: u32,
    pub(crate) vertices: u32,
    /// A second range of vertices (the far side of a seam; `high_vertices` 0 if none): stored
    /// vertices from `high_source` on go to the slots from `high_slot` on.
    pub(crate) high_slot: u32,
    pub(crate) high_source: u32,
    pub(crate) high_vertices: u32,
    /// The id of its first triangle, its first stored triangle, and how many.
    pub(crate) first_triangle: u32,
    pub(crate) triangle_source: u32,
    pub(crate) triangles: u32,
}

impl Segment {
    /// Added to a stored vertex index to give its chunk slot.
    pub(crate) fn vertex_delta(&self) -> i32 {
        self.vertex_slot.wrapping_sub(self.vertex_source) as i32
    }

    /// Added to a stored vertex index from `vertex_split()` on.
    pub(crate) fn high_delta(&self) -> i32 {
        self.high_slot.wrapping_sub(self.high_source) as i32
    }

    /// The first stored vertex index of the second range (u32::MAX: none).
    pub(crate) fn vertex_split(&self) -> u32 {
        if self.high_vertices > 0 {
            self.high_source
        } else {
            u32::MAX
        }
    }

    /// Whether `next` continues this segment: the same mapping, stored and numbered next to it.
    fn continued_by(&self, next: &Segment) -> bool {
        self.high_vertices == 0
            && next.high_vertices == 0
            && self.object == OBJECT_OF_VERTEX
            && next.object == OBJECT_OF_VERTEX
            && self.vertex_delta() == next.vertex_delta()
            && self.vertex_source + self.vertices == next.vertex_source
            && self.first_triangle + self.triangles == next.first_triangle
            && self.triangle_source + self.triangles == next.triangle_source
    }
}

/// A set of triangle ids whose per-frame data (transformed vertices, raster triangles,
/// interpolation planes, bins) is on the device at one time.  A frame of several chunks
/// streams them through twice: visibility first (the depth test is an order-independent
/// atomic minimum, so chunks compose exactly), then each chunk shades the pixels it won.
#[derive(Clone, Debug, Default)]
pub(crate) struct Chunk {
    /// The id of its first triangle; its ids span [first_triangle, first_triangle + span).
    pub(crate) first_triangle: u32,
    pub(crate) span: u32,
    /// Vertex slots used.
    pub(crate) vertex_slots: u32,
    pub(crate) segments: Vec<Segment>,
}

/// Most triangle ids and vertex slots one chunk may hold.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ChunkLimits {
    pub(crate) triangles: u32,
    pub(crate) vertices: u32,
}

impl ChunkLimits {
    /// No limit: the whole frame in one chunk.
    pub(crate) const NONE: ChunkLimits = ChunkLimits {
        triangles: u32::MAX,
        vertices: u32::MAX,
    };
}

impl Geometry {
    /// Splits the objects in `visible` (object indices, in order) into chunks within
    /// `limits`.  An object that does not fit a chunk is split into runs of whole blocks of
    /// CHUNK_BLOCK triangles; a single block always makes a chunk, so `limits` may be
    /// exceeded by one block's triangles or vertex window (see [`Geometry::chunk_floor`]).
    pub(crate) fn chunks(&self, visible: &[usize], limits: ChunkLimits) -> Vec<Chunk> {
        let mut chunks: Vec<Chunk> = Vec::new();
        let mut open: Option<Chunk> = None;
        let push = |open: &mut Option<Chunk>, chunks: &mut Vec<Chunk>, seg: Segment| {
            let fits = |c: &Chunk| {
                seg.first_triangle + seg.triangles - c.first_triangle <= limits.triangles
                    && c.vertex_slots + seg.vertices + seg.high_vertices <= limits.vertices
            };
            if open.as_ref().is_some_and(|c| !fits(c)) {
                chunks.extend(open.take());
            }
            let c = open.get_or_insert_with(|| Chunk {
                first_triangle: seg.first_triangle,
                ..Default::default()
            });
            let seg = Segment {
                vertex_slot: c.vertex_slots,
                high_slot: c.vertex_slots + seg.vertices,
                ..seg
            };
            c.vertex_slots += seg.vertices + seg.high_vertices;
            c.span = seg.first_triangle + seg.triangles - c.first_triangle;
            match c.segments.last_mut() {
                Some(last) if last.continued_by(&seg) => {
                    last.vertices += seg.vertices;
                    last.triangles += seg.triangles;
                }
                _ => c.segments.push(seg),
            }
        };
        for &i in visible {
            let r = &self.objects[i];
            // Small objects that own their vertices merge into runs (one dispatch for many);
            // larger ones keep their index, which lets vertex load their matrices once per
            // subgroup (vertex.comp).
            let object = if r.owner && r.vertices < MERGE_VERTICES {
                OBJECT_OF_VERTEX
            } else {
                i as u32
            };
            let whole = Segment {
                object,
                vertex_source: r.stored_vertex,
                vertices: r.vertices,
                first_triangle: r.first_triangle,
                triangle_source: r.stored_triangle,
                triangles: r.triangles,
                ..Default::default()
            };
            if r.triangles <= limits.triangles && r.vertices <= limits.vertices {
                push(&mut open, &mut chunks, whole);
                continue;
            }
            // Too large for any chunk: runs of blocks, each run within the limits.  A block
            // whose window is split (a seam) is a segment of its own.
            let windows = &self.windows[r.mesh];
            let mut b = 0;
            while b < windows.len() {
                let mut w = windows[b];
                let mut end = b + 1;
                while w.high.is_none() && end < windows.len() && windows[end].high.is_none() {
                    let [l, h] = windows[end].low;
                    let low = [w.low[0].min(l), w.low[1].max(h)];
                    let tris = (end + 1 - b) as u32 * CHUNK_BLOCK;
                    if tris > limits.triangles || low[1] - low[0] + 1 > limits.vertices {
                        break;
                    }
                    w.low = low;
                    end += 1;
                }
                let t0 = b as u32 * CHUNK_BLOCK;
                let t1 = (end as u32 * CHUNK_BLOCK).min(r.triangles);
                let [hs, he] = w.high.unwrap_or([1, 0]);
                push(
                    &mut open,
                    &mut chunks,
                    Segment {
                        object,
                        vertex_source: r.stored_vertex + w.low[0],
                        vertices: w.low[1] - w.low[0] + 1,
                        high_source: r.stored_vertex + hs,
                        high_vertices: he.wrapping_sub(hs).wrapping_add(1),
                        first_triangle: r.first_triangle + t0,
                        triangle_source: r.stored_triangle + t0,
                        triangles: t1 - t0,
                        ..Default::default()
                    },
                );
                b = end;
            }
        }
        chunks.extend(open);
        chunks
    }

    /// The smallest limits every chunk can keep: one block's triangles and the widest block
    /// window of any mesh.
    pub(crate) fn chunk_floor(&self) -> ChunkLimits {
        let widest = self
            .windows
            .iter()
            .flatten()
            .map(Window::vertices)
            .max()
            .unwrap_or(0);
        ChunkLimits {
            triangles: CHUNK_BLOCK,
            vertices: widest,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gpu::scene_data::geometry::tests::instanced;
    use crate::scene::{procedural, Camera, Material, Scene};
    use glam::{Mat4, Vec3};

    /// Checks that `chunks` cover the ids of `visible` exactly once, in order, within
    /// `limits`, and that every segment maps its triangles' stored vertices into its slots.
    fn check_chunks(
        g: &Geometry,
        indices: &[u32],
        visible: &[usize],
        chunks: &[Chunk],
        limits: ChunkLimits,
    ) {
        let mut ids = Vec::new();
        for c in chunks {
            assert!(
                c.span <= limits.triangles.max(CHUNK_BLOCK),
                "span {}",
                c.span
            );
            assert!(c.vertex_slots <= limits.vertices.max(g.chunk_floor().vertices));
            for seg in &c.segments {
                assert!(seg.first_triangle >= c.first_triangle);
                assert!(seg.first_triangle + seg.triangles <= c.first_triangle + c.span);
                assert!(seg.high_slot + seg.high_vertices <= c.vertex_slots);
                for k in 0..seg.triangles {
                    ids.push(seg.first_triangle + k);
                    for &v in &indices[3 * (seg.triangle_source + k) as usize..][..3] {
                        // As setup maps it.
                        let (delta, slot0, n, source) = if v >= seg.vertex_split() {
                            (
                                seg.high_delta(),
                                seg.high_slot,
                                seg.high_vertices,
                                seg.high_source,
                            )
                        } else {
                            (
                                seg.vertex_delta(),
                                seg.vertex_slot,
                                seg.vertices,
                                seg.vertex_source,
                            )
                        };
                        let slot = v.wrapping_add(delta as u32);
                        assert!(
                            slot >= slot0
                                && slot < slot0 + n
                                && v >= source
                                && v - source == slot - slot0,
                            "vertex {v} maps outside its segment's slots"
                        );
                    }
                }
            }
        }
        let expected: Vec<u32> = visible
            .iter()
            .flat_map(|&i| {
                let r = &g.objects[i];
                r.first_triangle..r.first_triangle + r.triangles
            })
            .collect();
        assert_eq!(ids, expected);
    }

    #[test]
    fn one_chunk_merges_owners_and_names_instances() {
        let scene = instanced(3);
        let (g, _, indices, _) = Geometry::build(&scene);
        let all: Vec<usize> = (0..scene.objects.len()).collect();
        let limits = ChunkLimits {
            triangles: u32::MAX,
            vertices: u32::MAX,
        };
        let chunks = g.chunks(&all, limits);
        assert_eq!(chunks.len(), 1);
        check_chunks(&g, &indices, &all, &chunks, limits);
        let objects: Vec<u32> = chunks[0].segments.iter().map(|s| s.object).collect();
        // The first torus owns its vertices; the instances name themselves; the cube owns its
        // vertices but its slots follow the instances', so it is a segment of its own.
        assert_eq!(objects, [OBJECT_OF_VERTEX, 1, 2, OBJECT_OF_VERTEX]);
        assert_eq!(chunks[0].vertex_slots as usize, scene.vertex_count());
        // Objects with their own meshes, in order, merge into one dispatch.
        let mut plain = Scene::new(Camera::default());
        let m = plain.add_material(Material::matte(Vec3::ONE));
        for k in 0..4 {
            plain.add_object(procedural::cube(1.0 + k as f32), Mat4::IDENTITY, m);
        }
        let (g, _, _, _) = Geometry::build(&plain);
        assert_eq!(g.chunks(&[0, 1, 2, 3], limits)[0].segments.len(), 1);
        // A culled object in the middle breaks the run (the slots are packed).
        assert_eq!(g.chunks(&[0, 1, 3], limits)[0].segments.len(), 2);
    }

    #[test]
    fn large_objects_split_into_blocks_within_the_limits() {
        // 2 x 64 x 2048 = 262144 triangles: 8 blocks.
        let mut scene = Scene::new(Camera::default());
        let m = scene.add_material(Material::matte(Vec3::ONE));
        let big = scene.add_object(procedural::torus(1.0, 0.3, 2048, 64), Mat4::IDENTITY, m);
        scene.add_instance(&big, Mat4::from_translation(Vec3::X), m);
        scene.add_object(procedural::cube(1.0), Mat4::IDENTITY, m);
        let (g, _, indices, _) = Geometry::build(&scene);
        for visible in [vec![0, 1, 2], vec![1, 2], vec![0, 2]] {
            for triangles in [CHUNK_BLOCK, 3 * CHUNK_BLOCK, 100_000, 1 << 20] {
                let limits = ChunkLimits {
                    triangles,
                    vertices: 200_000,
                };
                let chunks = g.chunks(&visible, limits);
                check_chunks(&g, &indices, &visible, &chunks, limits);
                if triangles == CHUNK_BLOCK {
                    assert!(chunks.len() >= 8 * (visible.len() - 1));
                }
            }
        }
        // Each block of the torus uses a narrow window of its vertices.
        assert!(g.chunk_floor().vertices < 20_000, "{:?}", g.chunk_floor());
    }

    #[test]
    fn a_seam_block_gets_two_windows() {
        // A strip closing a loop of 100000 vertices: the last triangles use both ends.
        let n = 100_000u32;
        let block: Vec<[u32; 3]> = (0..1000u32).map(|k| [n - 1 - k, k, (k + 1) % n]).collect();
        let w = Window::of(&block);
        let [a, b] = w.high.expect("split");
        assert!(
            w.low[0] == 0 && w.low[1] >= 1000 && w.low[1] < 2000,
            "{w:?}"
        );
        assert!(a > n - 2000 && a <= n - 1000 && b == n - 1, "{w:?}");
        // Every index lies in one of the two.
        for &k in block.iter().flatten() {
            assert!((w.low[0]..=w.low[1]).contains(&k) || (a..=b).contains(&k));
        }
        assert!(w.vertices() < 4000);
        // A dense block keeps one window.
        let dense: Vec<[u32; 3]> = (0..1000u32).map(|k| [k, k + 1, k + 2]).collect();
        assert_eq!(
            Window::of(&dense),
            Window {
                low: [0, 1001],
                high: None
            }
        );
    }
}
