// The one definition of every constant and struct shared by Rust and GLSL.
//
// This file is `include!`d twice: by the library (src/abi.rs), which expands it into `pub const`s
// and `#[repr(C)]` Pod structs, and by build.rs, which expands the same tokens into the GLSL header
// `abi.glsl` that every shader includes.  Change a field here and both sides change together.
//
// Layout rule (checked at compile time in src/abi.rs): every struct is a multiple of 16 bytes and
// every vec4/ivec4/uvec4/mat4 field sits at a 16-byte offset, so std430 (SSBO) and std140 (UBO,
// no arrays inside) agree with `repr(C)`.  No vec3: its std430 alignment is 16, not 12.
macro_rules! with_abi {
    ($emit:ident) => {
        $emit! {
            consts {
                /// log2 of the number of sub-pixel steps per pixel.  8 bits, like
                /// Vulkan's subPixelPrecisionBits on lavapipe, so the native pipeline
                /// snaps vertices to the same grid.
                SUBPIXEL_BITS: u32 = 8;
                /// Sub-pixel steps per pixel (1 << SUBPIXEL_BITS).
                SUBPIXEL_ONE: i32 = 1 << SUBPIXEL_BITS;
                /// Half a pixel in sub-pixel steps: pixel x has its centre at
                /// x * SUBPIXEL_ONE + SUBPIXEL_HALF.
                SUBPIXEL_HALF: i32 = SUBPIXEL_ONE / 2;
                /// Half the width of the guard band, in pixels, measured from the
                /// viewport centre.  Triangles are clipped to it in homogeneous space, so
                /// every snapped coordinate satisfies |X| < (GUARD_BAND_PX + MAX_VIEWPORT)
                /// * 256 < 2^24: vertices fit an i32 and edge functions, products of two
                /// differences below 2^25, stay below 2^51 in an i64.
                GUARD_BAND_PX: f32 = 32768.0;
                /// Largest accepted viewport side, in pixels (lavapipe's maximum).
                MAX_VIEWPORT: u32 = 16384;
                /// Side of a screen tile, in pixels.  One fill invocation handles one
                /// (triangle, tile) pair, so this bounds its loop to TILE_SIZE rows and
                /// TILE_SIZE^2 pixels, far under lavapipe's 65,535-iteration cap.
                TILE_SIZE: u32 = 16;
                /// Triangles touching at most this many tiles are binned by one
                /// invocation; larger ones by a whole workgroup striding over tiles.
                SMALL_TRI_MAX_TILES: u32 = 64;
                /// Invocations per workgroup of the one-dimensional stages.
                WG_SIZE: u32 = 64;
                /// Invocations of the single-workgroup tile scan.  Each one scans
                /// ceil(tiles / SCAN_WG_SIZE) <= 4096 tiles serially at 16384^2.
                SCAN_WG_SIZE: u32 = 256;
                /// Largest workgroup count per dispatch axis that every Vulkan device
                /// accepts; larger dispatches fold into a second axis.
                MAX_GROUPS_X: u32 = 65535;
                /// Triangle id of a pixel that no triangle covers.
                NO_TRIANGLE: u32 = 0xFFFFFFFF;
                /// StagePush.object of a dispatch over a run of objects: each vertex names
                /// its object (VertexIn.object) instead.
                OBJECT_OF_VERTEX: u32 = 0xFFFFFFFF;
                /// Vertices of a triangle clipped by the near, far and four guard planes.
                MAX_CLIP_VERTS: u32 = 9;
                /// Most lights a scene may hold: bounds the shade loop.
                MAX_LIGHTS: u32 = 4096;
                /// Lights also held in a uniform buffer, which lavapipe reads faster than a
                /// storage buffer: 200 LightGpu are 16000 bytes, within the 16 KiB every Vulkan
                /// device allows a uniform buffer.  Scenes with more read the storage buffer.
                MAX_UBO_LIGHTS: u32 = 200;
                /// ObjectGpu.flags bit: the material is one-sided, cull back faces.
                OBJECT_CULL_BACK: u32 = 1;
                /// ObjectGpu.flags bit: the material is a cut-out (its MATERIAL_ALPHA_SHIFT
                /// threshold is above 0): setup marks its triangles TRI_CUTOUT and
                /// RASTER_CUTOUT.
                OBJECT_CUTOUT: u32 = 2;
                /// TriRecord.info bit: the triangle faces away (drawn because two-sided).
                TRI_BACK: u32 = 1;
                /// TriRecord.info: bits TRI_EDGE_SHIFT + k are the triangle's polygon-edge
                /// bits (edge k runs from vertex k to vertex k + 1), copied from edges[] by
                /// setup when a wireframe is drawn.
                TRI_EDGE_SHIFT: u32 = 1;
                /// TriRecord.info bit: the material is one-sided (back faces are culled), for
                /// the clipping pass of setup.
                TRI_CULL_BACK: u32 = 16;
                /// TriRecord.info: the material index sits in the bits from this one up (so a
                /// scene may hold 2^26 materials, far beyond what any device's buffers hold).
                TRI_MATERIAL_SHIFT: u32 = 6;
                /// TriRecord.info bit: the material is a cut-out (OBJECT_CUTOUT), for the
                /// clipping pass of setup.
                TRI_CUTOUT: u32 = 32;
                /// FrameUniforms.skips bit: cull back faces of one-sided materials (else they
                /// are binned and filled, and fill discards them).
                SKIP_BACKFACE: u32 = 1;
                /// FrameUniforms.skips bit: cull triangles beyond one side of the frustum
                /// before clipping.
                SKIP_TRI_FRUSTUM: u32 = 2;
                /// FrameUniforms.skips bit: cull zero-area and no-pixel-centre triangles (else
                /// they are binned over the tiles their vertices span, and fill discards them).
                SKIP_DEGENERATE: u32 = 4;
                /// FrameUniforms.skips bit: shade only tiles with bin entries.
                SKIP_EMPTY_TILES: u32 = 8;
                /// FrameUniforms.skips bit: fill covered tiles without solving row spans.
                SKIP_COVERED_TILES: u32 = 16;
                /// FrameUniforms.skips bit: triangles within one tile take the small-triangle
                /// path: no bin entry, fill reads them straight from raster[].
                SKIP_SMALL_TRIANGLES: u32 = 32;
                /// tile_count[] bit set by binning's count pass: small triangles touch this
                /// tile (so it is shaded); the low bits count its bin entries.
                TILE_HAS_SMALL: u32 = 0x80000000;
                /// Push constant of fill: the bin entries.
                FILL_BINS: u32 = 0;
                /// Push constant of fill: the small triangles, straight from raster[].
                FILL_SMALL: u32 = 1;
                /// RasterTri.flags bit: work done only to measure a skip; fill writes nothing.
                RASTER_DISCARD: u32 = 1;
                /// RasterTri.flags bit: the triangle's material is a cut-out; fill tests the
                /// alpha at each covered sample (SPEC_ALPHA_TEST), and the micro path leaves it
                /// to fill.
                RASTER_CUTOUT: u32 = 2;
                /// Specialization constant ids: the scene has point lights.
                SPEC_POINT: u32 = 0;
                /// The scene has spot lights.
                SPEC_SPOT: u32 = 1;
                /// The scene has directional lights.
                SPEC_DIRECTIONAL: u32 = 2;
                /// Some material has a non-zero k_s.
                SPEC_SPECULAR: u32 = 3;
                /// Some point or spot light has an attenuation other than (1, 0, 0) or a range.
                SPEC_ATTENUATION: u32 = 4;
                /// Some material is flat-shaded.
                SPEC_FLAT: u32 = 5;
                /// Some material is Gouraud-shaded.
                SPEC_GOURAUD: u32 = 6;
                /// Some material is Phong-, toon- or pbr-shaded (interpolated normals).
                SPEC_PHONG: u32 = 7;
                /// Some material is toon-shaded.
                SPEC_TOON: u32 = 8;
                /// A wireframe is drawn.
                SPEC_WIRE: u32 = 9;
                /// Some material uses Blinn-Phong.
                SPEC_BLINN: u32 = 10;
                /// Lights are read from the storage buffer (more than MAX_UBO_LIGHTS, or the
                /// general variant); else from the uniform buffer.
                SPEC_LIGHTS_SSBO: u32 = 11;
                /// The objects use more than one material (or the general variant); else
                /// shade reads the one material from FrameUniforms.material_*, a uniform read,
                /// instead of from the storage buffer, which lavapipe reads lane by lane.
                SPEC_MATERIALS_VARY: u32 = 12;
                /// The scene has more than one object (or the general variant); else vertex
                /// reads the object's matrices from FrameUniforms.object_*, a uniform read.
                SPEC_OBJECTS_VARY: u32 = 13;
                /// Some material has a texture map on a mesh with texture coordinates.
                SPEC_TEXTURES: u32 = 14;
                /// Texture maps are sampled with the nearest filter (each SPEC_FILTER_* is
                /// set for the frame's filter only; the general variant has all four and reads
                /// FrameUniforms.texture_filter).
                SPEC_FILTER_NEAREST: u32 = 15;
                /// ... with the bilinear filter.
                SPEC_FILTER_BILINEAR: u32 = 16;
                /// ... with the trilinear filter.
                SPEC_FILTER_TRILINEAR: u32 = 17;
                /// ... with the anisotropic filter.
                SPEC_FILTER_ANISOTROPIC: u32 = 18;
                /// Some textured material has a map in slot MAP_k: constant SPEC_MAP_FIRST + k.
                SPEC_MAP_FIRST: u32 = 19;
                /// The frame has several samples per pixel (FrameUniforms.samples > 1): fill
                /// tests every sample, shade resolves them.  Off, both take the one-sample path.
                SPEC_MULTISAMPLE: u32 = 25;
                /// Most samples per pixel (FrameUniforms.samples); the counts offered are the
                /// powers of two up to it, at Vulkan's standard sample positions.
                MAX_SAMPLES: u32 = 16;
                /// Sample positions are multiples of 1 / SAMPLE_GRID of a pixel (Vulkan's
                /// standard positions are on a 16 x 16 grid), exact in the 8 sub-pixel bits:
                /// position k is k * (SUBPIXEL_ONE / SAMPLE_GRID) sub-pixel steps.
                SAMPLE_GRID: u32 = 16;
                /// FrameUniforms.sample_mode.x bit: shade at every sample (supersampling), not
                /// once per pixel and visible triangle.
                SAMPLE_SHADE_EACH: u32 = 1;
                /// FrameUniforms.sample_mode.x bit: samples whose triangles share a vertex
                /// with the group's first (not flat-shaded) join its group (contract step 8).
                SAMPLE_MERGE_SURFACES: u32 = 2;
                /// Some light casts shadows: shade (and vertex, setup) look its maps up.
                SPEC_SHADOWS: u32 = 26;
                /// The shadow filter's radius r is read from FrameUniforms.shadow.z (the
                /// general variant); else it is SPEC_SHADOW_PCF_R1 + 2 SPEC_SHADOW_PCF_R2, a
                /// constant, so that the filter's loops unroll.
                SPEC_SHADOW_PCF_VARY: u32 = 27;
                /// Bit 0 of the constant filter radius.
                SPEC_SHADOW_PCF_R1: u32 = 28;
                /// Bit 1 of the constant filter radius.
                SPEC_SHADOW_PCF_R2: u32 = 29;
                /// The micro-triangle path of setup (setup.comp): triangles of at most 2x2
                /// pixels are filled there, with no raster triangle, bins or fill invocation.
                SPEC_MICRO: u32 = 30;
                /// Some material is pbr-shaded (the metallic-roughness BRDF).
                SPEC_PBR: u32 = 31;
                /// Some drawn object has a cut-out material (OBJECT_CUTOUT): fill tests the
                /// alpha of RASTER_CUTOUT triangles at each covered sample.
                SPEC_ALPHA_TEST: u32 = 32;
                /// Number of specialization constants (the last one + 1).
                SPEC_COUNT: u32 = 33;
                /// Shadow map views held in the views' uniform buffer (ShadowViewGpu, 96 bytes
                /// each: 9216 bytes, within the 16 KiB every device allows): six per point
                /// light, so at most 16 casting lights.
                MAX_SHADOW_VIEWS: u32 = 96;
                /// LightGpu.shadow of a light that casts no shadows.
                NO_SHADOW: u32 = 0xFFFFFFFF;
                /// FrameUniforms.wire_mode: no wireframe.
                WIRE_OFF: u32 = 0;
                /// FrameUniforms.wire_mode: polygon edges drawn over the shaded image.
                WIRE_OVER: u32 = 1;
                /// FrameUniforms.wire_mode: polygon edges alone: visible surfaces take the
                /// background colour, so hidden lines are removed.
                WIRE_ALONE: u32 = 2;
                /// setup outcome of an input triangle: at least one fan triangle drawn.
                OUTCOME_DRAWN: u32 = 0;
                /// setup outcome: culled as back-facing.
                OUTCOME_BACKFACE: u32 = 1;
                /// setup outcome: outside the frustum or a clip plane.
                OUTCOME_FRUSTUM: u32 = 2;
                /// setup outcome: zero area, no pixel centre, or non-finite.
                OUTCOME_DEGENERATE: u32 = 3;
                /// setup outcome: not a triangle of this dispatch (padding lanes).
                OUTCOME_NONE: u32 = 4;
                /// LightGpu.kind of a point light.
                LIGHT_POINT: u32 = 0;
                /// LightGpu.kind of a spot light.
                LIGHT_SPOT: u32 = 1;
                /// LightGpu.kind of a directional light.
                LIGHT_DIRECTIONAL: u32 = 2;
                /// MaterialGpu.mode.x: flat shading (centroid, face normal).
                SHADING_FLAT: u32 = 0;
                /// MaterialGpu.mode.x: Gouraud shading (colours from the vertex stage).
                SHADING_GOURAUD: u32 = 1;
                /// MaterialGpu.mode.x: Phong shading (interpolated normals).
                SHADING_PHONG: u32 = 2;
                /// MaterialGpu.mode.x: toon shading, with mode.z bands.
                SHADING_TOON: u32 = 3;
                /// MaterialGpu.mode.x: the metallic-roughness BRDF per pixel; kd.rgb is then
                /// the base colour, ka.w the metalness, kd.w the roughness and ks.rgb the
                /// emission.
                SHADING_PBR: u32 = 4;
                /// MaterialGpu.mode.y bit: Blinn-Phong specular with the half vector.
                MATERIAL_BLINN: u32 = 1;
                /// MaterialGpu.mode.y, the bits from this one up: a cut-out's smallest kept
                /// texel alpha, 0..=256 (raster::alpha_threshold; 0 keeps every sample, 256
                /// none).  A sample is kept when the alpha map's nearest level-0 texel at its
                /// texture coordinates (255 without the map) has at least this alpha.
                MATERIAL_ALPHA_SHIFT: u32 = 8;
                /// Largest texture side in texels: larger images are halved on loading
                /// until they fit.  8192^2 texels are 256 MiB, with the pyramid 341 MiB,
                /// which keeps one texture within the allocations every device we run on
                /// makes, and texel indices far below 2^32.
                MAX_TEXTURE_SIZE: u32 = 8192;
                /// Most samples the anisotropic filter takes along a footprint.
                MAX_ANISOTROPY: u32 = 16;
                /// Map slots of a material (MaterialGpu.mode.w bit MAP_* set: the map is used).
                MAP_DIFFUSE: u32 = 0;
                /// Ambient map slot.
                MAP_AMBIENT: u32 = 1;
                /// Specular map slot.
                MAP_SPECULAR: u32 = 2;
                /// Shininess map slot.
                MAP_SHININESS: u32 = 3;
                /// Bump (height) map slot.
                MAP_BUMP: u32 = 4;
                /// Tangent-space normal map slot.
                MAP_NORMAL: u32 = 5;
                /// Alpha (cut-out) map slot, read by fill alone (MATERIAL_ALPHA_SHIFT).
                MAP_ALPHA: u32 = 6;
                /// Map slots that shade samples (those below MAP_ALPHA): each has its
                /// specialization constant SPEC_MAP_FIRST + k.
                MAP_SHADED_KINDS: u32 = 6;
                /// Map slots per material.
                MAP_KINDS: u32 = 7;
                /// A texture axis's wrap mode (MapGpu.flags, bits 0-1 for u, 2-3 for v):
                /// coordinates repeat with period 1.
                WRAP_REPEAT: u32 = 0;
                /// ... coordinates outside [0, 1] take the edge texel.
                WRAP_CLAMP: u32 = 1;
                /// ... the texture repeats mirrored every other period (GL's MIRRORED_REPEAT).
                WRAP_MIRROR: u32 = 2;
                /// Shift of v's wrap mode in MapGpu.flags.
                MAP_WRAP_V_SHIFT: u32 = 2;
                /// FrameUniforms.texture_filter: nearest texel of level 0.
                FILTER_NEAREST: u32 = 0;
                /// Bilinear on level 0.
                FILTER_BILINEAR: u32 = 1;
                /// Trilinear between two mip levels.
                FILTER_TRILINEAR: u32 = 2;
                /// Up to MAX_ANISOTROPY trilinear samples along the footprint's major axis.
                FILTER_ANISOTROPIC: u32 = 3;

                /// Descriptor bindings (one set, shared by every stage).
                BIND_FRAME: u32 = 0;
                /// Input vertices (VertexIn).
                BIND_VERTICES: u32 = 1;
                /// Input triangles: three uint indices each.
                BIND_INDICES: u32 = 2;
                /// Objects (ObjectGpu).
                BIND_OBJECTS: u32 = 3;
                /// Materials (MaterialGpu).
                BIND_MATERIALS: u32 = 4;
                /// Lights (LightGpu).
                BIND_LIGHTS: u32 = 5;
                /// vertex -> setup: clip-space positions, one vec4 per vertex.
                BIND_CLIP: u32 = 6;
                /// vertex -> shade: world-space attributes (VertexOut).
                BIND_WORLD: u32 = 7;
                /// setup -> binning, fill: snapped triangles (RasterTri).
                BIND_RASTER: u32 = 8;
                /// setup -> shade: per input triangle, what shade needs to rebuild it
                /// (TriRecord): the visibility buffer's triangle table.
                BIND_TRIS: u32 = 9;
                /// Counters and indirect dispatch arguments (Counters).
                BIND_COUNTERS: u32 = 10;
                /// binning: triangles per tile, then the scatter cursor per tile.
                BIND_TILE_COUNT: u32 = 11;
                /// binning -> shade: the tiles with at least one bin entry, compacted.
                BIND_TILE_LIST: u32 = 12;
                /// binning: raster triangles too large for one invocation.
                BIND_LARGE: u32 = 13;
                /// binning -> fill: bin entries, uvec2(raster triangle, tile), by tile.
                BIND_BINS: u32 = 14;
                /// fill -> shade: 64-bit (depth bits << 32 | triangle id) per pixel.
                BIND_DEPTH: u32 = 15;
                /// shade -> host: RGBA8 per pixel.
                BIND_COLOR: u32 = 16;
                /// Input triangles' polygon-edge bits, one uint each (see INTERP_EDGE_SHIFT).
                BIND_EDGES: u32 = 17;
                /// binning -> fill: raster triangles within one tile (the small-triangle path).
                BIND_SMALL: u32 = 18;
                /// The first MAX_UBO_LIGHTS lights again, as a uniform buffer.
                BIND_LIGHTS_UBO: u32 = 19;
                /// Texture coordinates, one vec2 per input vertex (a placeholder when no
                /// textured material is drawn).
                BIND_UVS: u32 = 20;
                /// Texels of every texture and mip level, one packUnorm4x8 uint each.
                BIND_TEXELS: u32 = 21;
                /// Where each mip level lies in texels[] (TexLevelGpu).
                BIND_TEX_LEVELS: u32 = 22;
                /// The maps of every material (MapGpu), MAP_KINDS per material.
                BIND_MAPS: u32 = 23;
                /// The shadow maps' views (ShadowViewGpu, a uniform buffer of MAX_SHADOW_VIEWS),
                /// a point light's six faces in a row.
                BIND_SHADOW_VIEWS: u32 = 24;
                /// The shadow maps' texels: nearest depth z/w, one float each (infinity where
                /// no triangle covers the texel), every map row-major, one after another.
                BIND_SHADOW_MAPS: u32 = 25;
                /// setup -> its clipping pass: the triangles (their TriRecord index) that cross
                /// the near or far plane or the guard band, one uint each.
                BIND_CLIP_LIST: u32 = 26;
                /// vertex -> shade: Gouraud colours per vertex (GouraudColors), written only in
                /// scenes with a Gouraud material (a minimal buffer otherwise).
                BIND_GOURAUD: u32 = 27;
                /// Number of bindings.
                BINDING_COUNT: u32 = 28;

                /// Descriptor bindings of the native graphics pipeline (shaders/native.vert and
                /// native.frag, set 0): the frame's uniforms (FrameUniforms).
                NATIVE_BIND_FRAME: u32 = 0;
                /// Native pipeline: objects (ObjectGpu), matrices and material.
                NATIVE_BIND_OBJECTS: u32 = 1;
                /// Native pipeline: materials (MaterialGpu).
                NATIVE_BIND_MATERIALS: u32 = 2;
                /// Native pipeline: lights (LightGpu).
                NATIVE_BIND_LIGHTS: u32 = 3;
                /// Number of bindings of the native pipeline.
                NATIVE_BINDING_COUNT: u32 = 4;

                /// Push constant of indirect.comp: fill Counters.args_raster.
                INDIRECT_RASTER: u32 = 0;
                /// Push constant of indirect.comp: fill Counters.args_large.
                INDIRECT_LARGE: u32 = 1;
                /// Push constant of indirect.comp: fill Counters.args_fill.
                INDIRECT_FILL: u32 = 2;
                /// Push constant of indirect.comp: fill Counters.args_shade.
                INDIRECT_SHADE: u32 = 3;
                /// Push constant of indirect.comp: fill Counters.args_small.
                INDIRECT_SMALL: u32 = 4;
                /// Push constant of indirect.comp: fill Counters.args_clip.
                INDIRECT_CLIP: u32 = 5;
                /// Push constant of setup: a chunked frame's shading pass, whose visibility is
                /// already in the depth buffer (the micro-triangle path only marks tiles).
                SETUP_TILES_ONLY: u32 = 1;
                /// Most extent in sub-pixel steps (4 px) of a triangle taking the
                /// micro-triangle path: its edge values relative to a vertex then stay below
                /// 2^23, exact in 32-bit integers.
                MICRO_SPAN: i32 = 1024;
                /// Push constant of the binning passes: count entries per tile.
                BINNING_COUNT: u32 = 0;
                /// Push constant of the binning passes: scatter entries into bins.
                BINNING_SCATTER: u32 = 1;
            }
            structs {
                /// Per-frame constants (uniform buffer).
                struct FrameUniforms {
                    /// Viewport width in pixels.
                    width: uint,
                    /// Viewport height in pixels.
                    height: uint,
                    /// Tiles per row.
                    tiles_x: uint,
                    /// Tile rows.
                    tiles_y: uint,
                    /// Number of lights.
                    light_count: uint,
                    /// Number of input vertices.
                    vertex_count: uint,
                    /// Number of input triangles.
                    triangle_count: uint,
                    /// Capacity of the RasterTri buffer.
                    raster_capacity: uint,
                    /// Capacity of the bin entry buffer.
                    bin_capacity: uint,
                    /// Capacity of the large-triangle list.
                    large_capacity: uint,
                    /// First image row of the band this frame renders (frames taller than one
                    /// storage buffer binding allows are rendered in horizontal bands).
                    band_y0: uint,
                    /// Rows in the band; the per-pixel buffers hold width * band_rows.
                    band_rows: uint,
                    /// WIRE_* mode of the wireframe.
                    wire_mode: uint,
                    /// SKIP_* bits: which skips are on.
                    skips: uint,
                    /// FILTER_* of the texture maps.
                    texture_filter: uint,
                    /// Samples per pixel, 1 to MAX_SAMPLES; the per-pixel depth buffer holds
                    /// a pixel's samples together, sample s of pixel p at p * samples + s.
                    samples: uint,
                    /// NDC -> sub-pixel scale: (width * 128, height * 128, guard x, guard y),
                    /// where the guard band is |x_ndc| <= guard x.
                    ndc_scale: vec4,
                    /// Ambient intensity I_a (rgb).
                    ambient: vec4,
                    /// Background colour (rgba, 0..1).
                    background: vec4,
                    /// Where the view vector points (`Camera::viewer`): the camera position
                    /// (xyz, w = 1), or for an orthographic camera the unit direction towards
                    /// it (w = 0).
                    eye: vec4,
                    /// Wireframe colour (rgb, 0..1) and line width in pixels (w).
                    wire: vec4,
                    /// Sample positions, one byte per sample (sample s in byte s % 4 of word
                    /// s / 4): x in the low nibble, y in the high one, in 1 / SAMPLE_GRID px
                    /// from the pixel's top-left corner.
                    sample_positions: uvec4,
                    /// The smallest and largest sample offsets in sub-pixel steps, (min x,
                    /// min y, max x, max y): (128, 128, 128, 128) for one sample at the centre.
                    /// Bounding boxes and tile tests use them.
                    sample_box: ivec4,
                    /// Flags of the resolve: bit 0, shade every sample (else once per
                    /// pixel and visible triangle).
                    sample_mode: uvec4,
                    /// The material every object uses, when they use one (MaterialGpu's
                    /// members; read by shade without SPEC_MATERIALS_VARY): k_a.
                    material_ka: vec4,
                    /// Its k_d.
                    material_kd: vec4,
                    /// Its k_s and shininess.
                    material_ks: vec4,
                    /// Its mode.
                    material_mode: uvec4,
                    /// The scene's object, when it has one (read by vertex without
                    /// SPEC_OBJECTS_VARY): ObjectGpu.mvp.
                    object_mvp: mat4,
                    /// Its model matrix.
                    object_model: mat4,
                    /// Its normal matrix, column 0.
                    object_normal0: vec4,
                    /// Column 1.
                    object_normal1: vec4,
                    /// Column 2.
                    object_normal2: vec4,
                    /// Its material and OBJECT_* flags (read by setup without
                    /// SPEC_OBJECTS_VARY); z, w unused.
                    object_info: uvec4,
                    /// Device addresses (bufferDeviceAddress) of the buffers whose size grows
                    /// with the scene, which the shaders reach through buffer references
                    /// rather than bindings, so that no maxStorageBufferRange (128 MiB on
                    /// lavapipe) limits a scene: input vertices (VertexIn).
                    addr_vertices: uint64_t,
                    /// Input triangles: three uint indices each.
                    addr_indices: uint64_t,
                    /// Input triangles' polygon-edge bits.
                    addr_edges: uint64_t,
                    /// vertex -> setup: clip-space positions (vec4).
                    addr_clip: uint64_t,
                    /// vertex -> shade: world-space attributes (VertexOut).
                    addr_world: uint64_t,
                    /// setup -> binning, fill: snapped triangles (RasterTri).
                    addr_raster: uint64_t,
                    /// setup -> shade: the triangle table (TriRecord).
                    addr_tris: uint64_t,
                    /// setup -> its clipping pass: triangles to clip (uint).
                    addr_clip_list: uint64_t,
                    /// vertex -> shade: Gouraud colours (GouraudColors).
                    addr_gouraud: uint64_t,
                    /// binning: raster triangles too large for one invocation (uint).
                    addr_large: uint64_t,
                    /// binning -> fill: bin entries (uvec2).
                    addr_bins: uint64_t,
                    /// binning -> fill: small raster triangles (uint).
                    addr_small: uint64_t,
                    /// Texture coordinates (vec2 per vertex).
                    addr_uvs: uint64_t,
                    /// Texels (uint, packUnorm4x8).
                    addr_texels: uint64_t,
                    /// Shadow lookup: (depth bias, normal offset, both in texels, filter
                    /// radius r, number of casting lights); the filter takes (2r + 1)^2
                    /// texels.
                    shadow: vec4,
                }
                /// The push constant of every compute stage (StagePush in GLSL).  Vertex and
                /// setup run over segments: a run of objects, one instance of a shared mesh, or
                /// the part of an object that falls in one chunk of a streamed frame.  Stored
                /// geometry (vertices, indices, edges) is read at `source`; the per-frame
                /// buffers (clip, world, interp) hold the chunk only, indexed from 0.
                struct StagePush {
                    /// The pass of a multi-pass shader: INDIRECT_*, BINNING_*, FILL_*.
                    mode: uint,
                    /// vertex: the chunk's slot of the segment's first vertex (clip[], world[]).
                    /// setup: the id of the segment's first triangle (its number in the scene).
                    /// shade: the id of the chunk's first triangle.
                    first: uint,
                    /// vertex and setup: the number of vertices or triangles in the segment.
                    /// shade: the number of triangle ids in the chunk (pixels won by others are
                    /// left alone).
                    count: uint,
                    /// vertex and setup: the stored vertex or triangle the segment starts at.
                    source: uint,
                    /// vertex and setup: the object (ObjectGpu) of the segment, or
                    /// OBJECT_OF_VERTEX.
                    object: uint,
                    /// setup: added to a stored vertex index to give the vertex's chunk slot.
                    vertex_delta: int,
                    /// setup and fill: the id of the chunk's first triangle; interp[] holds
                    /// triangle id - triangle_base.
                    triangle_base: uint,
                    /// setup: stored vertex indices from this one on (the far side of a seam)
                    /// take vertex_delta_high instead; 0xFFFFFFFF: none.
                    vertex_split: uint,
                    /// setup: the delta of the vertices from vertex_split on.
                    vertex_delta_high: int,
                    /// Unused.
                    pad0: uint,
                    /// Unused.
                    pad1: uint,
                    /// Unused.
                    pad2: uint,
                }
                /// The push constant of the native pipeline's shaders (one draw per object).
                struct NativePush {
                    /// Index into objects[].
                    object: uint,
                    /// Id of the object's first triangle: gl_PrimitiveID is added to it.
                    first_triangle: uint,
                    /// Unused.
                    pad0: uint,
                    /// Unused.
                    pad1: uint,
                }
                /// One input vertex, in object space.
                struct VertexIn {
                    /// Position x.
                    px: float,
                    /// Position y.
                    py: float,
                    /// Position z.
                    pz: float,
                    /// Index of the object (ObjectGpu) this vertex belongs to.
                    object: uint,
                    /// Unit normal x.
                    nx: float,
                    /// Unit normal y.
                    ny: float,
                    /// Unit normal z.
                    nz: float,
                    /// Unused.
                    pad: uint,
                }
                /// One object: transforms and material.
                struct ObjectGpu {
                    /// projection * view * model, as f32, computed once on the host.
                    mvp: mat4,
                    /// Model (object -> world) matrix.
                    model: mat4,
                    /// Normal matrix (inverse transpose of the model's 3x3), column 0.
                    normal0: vec4,
                    /// Normal matrix column 1.
                    normal1: vec4,
                    /// Normal matrix column 2.
                    normal2: vec4,
                    /// Index of the material.
                    material: uint,
                    /// OBJECT_* flags.
                    flags: uint,
                    /// Unused.
                    pad0: uint,
                    /// Unused.
                    pad1: uint,
                }
                /// Phong material coefficients.
                struct MaterialGpu {
                    /// k_a (rgb).
                    ka: vec4,
                    /// k_d (rgb).
                    kd: vec4,
                    /// k_s (rgb) and the shininess n in w.
                    ks: vec4,
                    /// (SHADING_*, MATERIAL_* flags, toon bands, bit MAP_* set for each map
                    /// the material uses).
                    mode: uvec4,
                }
                /// One map of a material: maps[material * MAP_KINDS + MAP_*].
                struct MapGpu {
                    /// Texture-coordinate transform: uv * xy + zw (MTL -s, -o).
                    transform: vec4,
                    /// The texture's level 0 in tex_levels[]; its levels follow.
                    first_level: uint,
                    /// Number of mip levels.
                    levels: uint,
                    /// The WRAP_* mode of u (bits 0-1) and of v (bits 2-3, MAP_WRAP_V_SHIFT).
                    flags: uint,
                    /// Bump maps: the slope of a height step of 1 per texel (MTL -bm).
                    strength: float,
                    /// Width of level 0 in texels; level k is max(1, width >> k) wide.
                    width: uint,
                    /// Height of level 0 in texels; level k is max(1, height >> k) high.
                    height: uint,
                    /// A rotated transform's cross terms: u' = transform.x u + cross_u v +
                    /// transform.z ...
                    cross_u: float,
                    /// ... and v' = cross_v u + transform.y v + transform.w.
                    cross_v: float,
                }
                /// One mip level of a texture in texels[].
                struct TexLevelGpu {
                    /// Index of its first texel (row 0, the top of the image).
                    offset: uint,
                    /// Width in texels.
                    width: uint,
                    /// Height in texels.
                    height: uint,
                    /// Unused.
                    pad: uint,
                }
                /// One light.
                struct LightGpu {
                    /// World position (xyz); w unused.
                    position: vec4,
                    /// Unit direction the light travels (spot axis v_s, or the directional
                    /// light's direction); w = cos(cutoff) of a spot.
                    direction: vec4,
                    /// RGB intensity I_p; w = the spot falloff exponent e.
                    intensity: vec4,
                    /// Attenuation 1/(a + b d + c d^2): (a, b, c), and in w the range r of a
                    /// light that reaches only so far (window clamp(1 - (d/r)^4, 0, 1)^2), 0
                    /// for none.
                    attenuation: vec4,
                    /// LIGHT_* kind.
                    kind: uint,
                    /// Its first shadow map view in shadow_views[] (a point light's six faces
                    /// follow it), or NO_SHADOW.
                    shadow: uint,
                    /// Unused.
                    pad1: uint,
                    /// Unused.
                    pad2: uint,
                }
                /// One shadow map: the light's view and where its texels lie.
                struct ShadowViewGpu {
                    /// World -> clip of the map (depth z/w in [0, 1]).
                    view_proj: mat4,
                    /// (world size of a texel: at view distance 1 for a perspective map, times
                    /// the point's clip w; everywhere for an orthographic one, 1 if
                    /// perspective else 0, and A = far / (near - far), B = near far / (near -
                    /// far) of a perspective map's clip z = A z_view + B = B - A w).
                    texel: vec4,
                    /// Index of the map's first texel in shadow_maps[].
                    first: uint,
                    /// Side of the map in texels.
                    size: uint,
                    /// Not about this view: slot j holds the index of the j-th casting light
                    /// (j < FrameUniforms.shadow.w), which shade's second light loop visits.
                    caster: uint,
                    /// Unused.
                    pad1: uint,
                }
                /// World-space vertex attributes written by the vertex stage.
                struct VertexOut {
                    /// World position (xyz) and the texture coordinate u (w; 0 without
                    /// texture maps).
                    position: vec4,
                    /// World normal (xyz, not normalised) and the texture coordinate v (w).
                    normal: vec4,
                }
                /// Gouraud colours of a vertex, written by the vertex stage beside its
                /// VertexOut (in a buffer of their own, so that scenes without Gouraud
                /// materials do not hold them, and each buffer fits one binding twice as
                /// long).
                struct GouraudColors {
                    /// The illumination at this vertex, front side (rgb, clamped).
                    front: vec4,
                    /// The same with the negated normal (back faces, two-sided).
                    back: vec4,
                }
                /// A snapped triangle ready for binning and fill, oriented so that its
                /// interior has positive edge functions.
                struct RasterTri {
                    /// Vertex 0 x, sub-pixel units.
                    x0: int,
                    /// Vertex 0 y.
                    y0: int,
                    /// Vertex 1 x.
                    x1: int,
                    /// Vertex 1 y.
                    y1: int,
                    /// Vertex 2 x.
                    x2: int,
                    /// Vertex 2 y.
                    y2: int,
                    /// Id of the input triangle it came from.
                    tri: uint,
                    /// RASTER_* flags.
                    flags: uint,
                    /// Pixel bounding box of the covered pixel centres, inclusive,
                    /// clamped to the viewport: (xmin, ymin, xmax, ymax).
                    bbox: ivec4,
                    /// Depth plane in pixels relative to the box's centre
                    /// o = (bbox.xy + bbox.zw + 1) / 2: z/w = x (px - o.x) + y (py - o.y) + z;
                    /// w unused.  Fitted by setup through the input triangle (or the largest
                    /// fan triangle of its clipped polygon).
                    depth: vec4,
                }
                /// What shade needs of a visible input triangle (the visibility buffer's
                /// triangle table, indexed by triangle id - StagePush.triangle_base): the chunk
                /// slots of its vertices in clip[] and world[], from which shade rebuilds the
                /// perspective-correct barycentrics at each pixel, and its material and flags.
                struct TriRecord {
                    /// Chunk slot of vertex 0 of the input triangle.
                    v0: uint,
                    /// Chunk slot of vertex 1.
                    v1: uint,
                    /// Chunk slot of vertex 2.
                    v2: uint,
                    /// TRI_* flags, and the material index from TRI_MATERIAL_SHIFT up.
                    info: uint,
                }
                /// Counters written by the GPU stages and read back by the host.
                struct Counters {
                    /// Raster triangles written by setup (may exceed capacity: re-run).
                    raster_count: uint,
                    /// Triangles in the large list (may exceed capacity: re-run).
                    large_count: uint,
                    /// Bin entries in total (may exceed capacity: re-run).
                    bin_total: uint,
                    /// Tiles with at least one bin entry.
                    tiles_nonempty: uint,
                    /// Input triangles culled as back-facing.
                    culled_backface: uint,
                    /// Input triangles outside the frustum or a clip plane.
                    culled_frustum: uint,
                    /// Input triangles of zero area, no pixel centre or non-finite positions.
                    culled_degenerate: uint,
                    /// Input triangles that needed clipping.
                    clipped: uint,
                    /// Pixels shaded.
                    pixels_shaded: uint,
                    /// Raster triangles in the small-triangle list.
                    small_count: uint,
                    /// Triangles in the clip list (at most the chunk's triangles).
                    clip_count: uint,
                    /// Triangles filled by setup's micro-triangle path.
                    micro_count: uint,
                    /// Indirect dispatch of the small-triangle binning passes.
                    args_raster: uvec4,
                    /// Indirect dispatch of the large-triangle binning passes.
                    args_large: uvec4,
                    /// Indirect dispatch of fill.
                    args_fill: uvec4,
                    /// Indirect dispatch of shade: one workgroup per non-empty tile.
                    args_shade: uvec4,
                    /// Indirect dispatch of fill over the small-triangle list.
                    args_small: uvec4,
                    /// Indirect dispatch of setup's clipping pass.
                    args_clip: uvec4,
                }
            }
        }
    };
}
