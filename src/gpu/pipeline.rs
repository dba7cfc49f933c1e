//! Compute pipelines of all stages, sharing one descriptor set layout.

use super::context::{vk_err, Context};
use super::shaders;
use crate::abi::*;
use crate::{Result, Stage};
use ash::vk;
use std::collections::HashMap;
use std::sync::Arc;

/// Specialization key: bit i is the value of specialization constant i (SPEC_*).
pub type SpecKey = u64;

/// The key of the general variant: every constant true, which handles every scene.
pub const GENERAL: SpecKey = (1 << SPEC_COUNT as u64) - 1;

/// Bytes of push constants: one [`StagePush`].
pub const PUSH_BYTES: u32 = std::mem::size_of::<crate::abi::StagePush>() as u32;

/// The stages that evaluate the illumination equation, specialised to one key.
#[derive(Clone, Copy)]
pub struct Lit {
    /// vertex stage (Gouraud colours).
    pub vertex: vk::Pipeline,
    /// setup stage, first pass (one object or several, wireframe edges).
    pub setup: vk::Pipeline,
    /// setup stage, clipping pass (shaders/setup_clip.comp).
    pub setup_clip: vk::Pipeline,
    /// shade stage.
    pub shade: vk::Pipeline,
}

/// The specialization constants the setup stage reads (setup.glsl): objects that vary, the
/// wireframe's edge bits, the micro-triangle path and the samples that rule it out.
pub const SETUP_SPEC_BITS: SpecKey =
    (1 << SPEC_OBJECTS_VARY) | (1 << SPEC_WIRE) | (1 << SPEC_MICRO) | (1 << SPEC_MULTISAMPLE);

/// Whether binding `b` of the compute stages is a uniform buffer (else a storage buffer).
pub fn is_uniform(b: u32) -> bool {
    b == BIND_FRAME || b == BIND_LIGHTS_UBO || b == BIND_SHADOW_VIEWS
}

/// The buffers whose size grows with the scene.  The addressed variant of the pipelines reaches
/// them by device address (FrameUniforms.addr_*, shaders/common.glsl), not through the
/// descriptor set, so that no binding's range (maxStorageBufferRange) limits a scene; there
/// their BIND_* numbers only name the renderer's buffer slots.
pub const ADDRESSED: [u32; 14] = [
    BIND_VERTICES,
    BIND_INDICES,
    BIND_EDGES,
    BIND_CLIP,
    BIND_WORLD,
    BIND_GOURAUD,
    BIND_RASTER,
    BIND_TRIS,
    BIND_CLIP_LIST,
    BIND_LARGE,
    BIND_BINS,
    BIND_SMALL,
    BIND_UVS,
    BIND_TEXELS,
];

/// Whether buffer slot `b` can be reached by device address (see [`ADDRESSED`]).
pub fn is_addressed(b: u32) -> bool {
    ADDRESSED.contains(&b)
}

/// The slots that are descriptor-set bindings of the variant (`addressed` or not).
pub fn bound(addressed: bool) -> impl Iterator<Item = u32> {
    (0..BINDING_COUNT).filter(move |&b| !(addressed && is_addressed(b)))
}

/// Every compute pipeline of the renderer, one descriptor set and the layout they share.
pub struct Pipelines {
    ctx: Arc<Context>,
    set_layout: vk::DescriptorSetLayout,
    pub(crate) layout: vk::PipelineLayout,
    pool: vk::DescriptorPool,
    pub(crate) set: vk::DescriptorSet,
    /// vertex, setup and shade per specialization key, created at first use (copies of the
    /// handles owned by `lighting` and `setups`).
    variants: HashMap<SpecKey, Lit>,
    /// The vertex and shade pipelines per key without SPEC_MICRO.
    lighting: HashMap<SpecKey, (vk::Pipeline, vk::Pipeline)>,
    /// The setup pipelines (first pass, clipping pass) per key of [`SETUP_SPEC_BITS`].
    setups: HashMap<SpecKey, (vk::Pipeline, vk::Pipeline)>,
    /// binning, small triangles.
    pub binning: vk::Pipeline,
    /// binning, large triangles.
    pub binning_large: vk::Pipeline,
    /// binning, tile prefix sum.
    pub binning_scan: vk::Pipeline,
    /// indirect arguments.
    pub indirect: vk::Pipeline,
    /// fill stage, one sample per pixel.
    pub fill: vk::Pipeline,
    /// fill stage, several samples per pixel (SPEC_MULTISAMPLE).  Two pipelines rather than a
    /// branch on the sample count: lavapipe runs both sides of a branch.
    pub fill_multi: vk::Pipeline,
    /// A shadow view's depth into its map (`shadow_resolve.comp`).
    pub shadow_resolve: vk::Pipeline,
    /// Whether this is the variant that reaches the [`ADDRESSED`] buffers by device address.
    pub addressed: bool,
}

impl Pipelines {
    /// Creates the layouts, the descriptor set and every pipeline.
    ///
    /// `addressed` chooses the variant that reaches the [`ADDRESSED`] buffers by device
    /// address (for scenes whose buffers exceed one binding) rather than through bindings.
    pub fn new(ctx: &Arc<Context>, addressed: bool) -> Result<Self> {
        let device = &ctx.device;
        let bindings: Vec<_> = bound(addressed)
            .map(|b| {
                let ty = if is_uniform(b) {
                    vk::DescriptorType::UNIFORM_BUFFER
                } else {
                    vk::DescriptorType::STORAGE_BUFFER
                };
                (b, ty, vk::ShaderStageFlags::COMPUTE)
            })
            .collect();
        let mut p = Pipelines {
            ctx: ctx.clone(),
            set_layout: vk::DescriptorSetLayout::null(),
            layout: vk::PipelineLayout::null(),
            pool: vk::DescriptorPool::null(),
            set: vk::DescriptorSet::null(),
            variants: HashMap::new(),
            setups: HashMap::new(),
            lighting: HashMap::new(),
            binning: vk::Pipeline::null(),
            binning_large: vk::Pipeline::null(),
            binning_scan: vk::Pipeline::null(),
            indirect: vk::Pipeline::null(),
            fill: vk::Pipeline::null(),
            fill_multi: vk::Pipeline::null(),
            shadow_resolve: vk::Pipeline::null(),
            addressed,
        };
        // SAFETY (this block): plain object creation on a valid device; on error the partially
        // filled struct is dropped, which destroys only the non-null handles.
        unsafe {
            p.set_layout = set_layout(device, &bindings, "")?;
            p.layout = pipeline_layout(
                device,
                p.set_layout,
                vk::ShaderStageFlags::COMPUTE,
                PUSH_BYTES,
                "",
            )?;
            let uniform = bound(addressed).filter(|&b| is_uniform(b)).count() as u32;
            let storage = bound(addressed).count() as u32 - uniform;
            (p.pool, p.set) = single_set(device, p.set_layout, uniform, storage, "")?;
            p.binning = p.create(Stage::Binning.name(), None)?;
            p.binning_large = p.create("binning_large", None)?;
            p.binning_scan = p.create("binning_scan", None)?;
            p.indirect = p.create("indirect", None)?;
            p.fill = p.create_fill(false)?;
            p.fill_multi = p.create_fill(true)?;
            p.shadow_resolve = p.create("shadow_resolve", None)?;
        }
        p.lit(GENERAL)?;
        Ok(p)
    }

    /// The lighting stages specialised to `key`, created the first time it is asked for.
    /// Pipelines are compiled at creation (or, on lavapipe, at their first dispatch), so a
    /// scene with new needs pays that once, never per frame.
    pub fn lit(&mut self, key: SpecKey) -> Result<Lit> {
        if let Some(v) = self.variants.get(&key) {
            return Ok(*v);
        }
        let (setup, setup_clip) = self.setup_passes(key & SETUP_SPEC_BITS)?;
        let (vertex, shade) = self.lighting_passes(key & !(1 << SPEC_MICRO))?;
        let lit = Lit {
            vertex,
            setup,
            setup_clip,
            shade,
        };
        self.variants.insert(key, lit);
        Ok(lit)
    }

    /// The two setup pipelines specialised to `key` (its [`SETUP_SPEC_BITS`] only), shared
    /// by every lighting variant with those bits: each pipeline is a compiled shader on the
    /// device, and llvmpipe evicts and recompiles its shaders once their total size passes a
    /// limit, so variants that differ only in what setup never reads must not multiply it.
    fn setup_passes(&mut self, key: SpecKey) -> Result<(vk::Pipeline, vk::Pipeline)> {
        if let Some(p) = self.setups.get(&key) {
            return Ok(*p);
        }
        let setup = self.specialized(Stage::Setup.name(), key)?;
        let clip = self
            .specialized("setup_clip", key)
            .inspect_err(|_| self.destroy(&[setup]))?;
        self.setups.insert(key, (setup, clip));
        Ok((setup, clip))
    }

    /// The vertex and shade pipelines specialised to `key` (which setup's bits alone do not
    /// change), shared by the variants that differ in those only (see [`Pipelines::setup_passes`]).
    fn lighting_passes(&mut self, key: SpecKey) -> Result<(vk::Pipeline, vk::Pipeline)> {
        if let Some(p) = self.lighting.get(&key) {
            return Ok(*p);
        }
        let vertex = self.specialized(Stage::Vertex.name(), key)?;
        let shade = self
            .specialized(Stage::Shade.name(), key)
            .inspect_err(|_| self.destroy(&[vertex]))?;
        self.lighting.insert(key, (vertex, shade));
        Ok((vertex, shade))
    }

    /// The pipeline of shader `name` with every SPEC_* constant taken from `key`'s bits.
    fn specialized(&self, name: &str, key: SpecKey) -> Result<vk::Pipeline> {
        let values: Vec<u32> = (0..SPEC_COUNT).map(|i| ((key >> i) & 1) as u32).collect();
        let entries: Vec<_> = (0..SPEC_COUNT)
            .map(|i| vk::SpecializationMapEntry {
                constant_id: i,
                offset: 4 * i,
                size: 4, // a bool specialization constant is a 32-bit value
            })
            .collect();
        let info = vk::SpecializationInfo::default()
            .map_entries(&entries)
            .data(bytemuck::cast_slice(&values));
        self.create(name, Some(&info))
    }

    fn destroy(&self, pipelines: &[vk::Pipeline]) {
        for &p in pipelines {
            // SAFETY: created by this device and never used in a submitted command buffer.
            unsafe { self.ctx.device.destroy_pipeline(p, None) };
        }
    }

    /// The SPIR-V of shader `stem` (`shaders/<stem>.comp`) in this variant: bound
    /// (`<stem>.spv`) or addressed (`<stem>.addr.spv`).
    fn module(&self, stem: &str) -> Result<&'static [u8]> {
        let file = if self.addressed {
            format!("{stem}.addr.spv")
        } else {
            format!("{stem}.spv")
        };
        shaders::ALL
            .iter()
            .find(|(name, _)| *name == file)
            .map(|(_, spirv)| *spirv)
            .ok_or_else(|| crate::Error::Internal(format!("no shader module {file}")))
    }

    /// The pipeline of shader `name` (its file stem, [`Pipelines::module`]).
    /// The fill stage with SPEC_MULTISAMPLE set to `multisample`.
    fn create_fill(&self, multisample: bool) -> Result<vk::Pipeline> {
        let entries = [vk::SpecializationMapEntry {
            constant_id: SPEC_MULTISAMPLE,
            offset: 0,
            size: 4, // a bool specialization constant is a 32-bit value
        }];
        let value = multisample as u32;
        let info = vk::SpecializationInfo::default()
            .map_entries(&entries)
            .data(bytemuck::bytes_of(&value));
        self.create(Stage::Fill.name(), Some(&info))
    }

    fn create(&self, name: &str, spec: Option<&vk::SpecializationInfo>) -> Result<vk::Pipeline> {
        let device = &self.ctx.device;
        let spirv = self.module(name)?;
        let code = ash::util::read_spv(&mut std::io::Cursor::new(spirv)).map_err(|e| {
            crate::Error::Internal(format!("the SPIR-V of {name} does not parse: {e}"))
        })?;
        // SAFETY: the SPIR-V was produced by shaderc at build time for Vulkan 1.2; the module
        // is destroyed right after pipeline creation, which Vulkan allows.
        unsafe {
            let module = device
                .create_shader_module(&vk::ShaderModuleCreateInfo::default().code(&code), None)
                .map_err(vk_err(format!("creating the shader module {name}")))?;
            let mut stage = vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::COMPUTE)
                .module(module)
                .name(c"main");
            if let Some(spec) = spec {
                stage = stage.specialization_info(spec);
            }
            let info = [vk::ComputePipelineCreateInfo::default()
                .stage(stage)
                .layout(self.layout)];
            let result = device.create_compute_pipelines(vk::PipelineCache::null(), &info, None);
            device.destroy_shader_module(module, None);
            result
                .map(|v| v[0])
                .map_err(|(_, e)| vk_err(format!("creating the pipeline {name}"))(e))
        }
    }
}

/// A descriptor pool holding exactly one set of `layout`, which has `uniform` uniform buffers
/// and `storage` storage buffers; `what` qualifies the object names in errors.
///
/// # Safety
/// `device` must be valid and `layout` created from it.
pub(crate) unsafe fn single_set(
    device: &ash::Device,
    layout: vk::DescriptorSetLayout,
    uniform: u32,
    storage: u32,
    what: &str,
) -> Result<(vk::DescriptorPool, vk::DescriptorSet)> {
    let sizes = [
        vk::DescriptorPoolSize::default()
            .ty(vk::DescriptorType::UNIFORM_BUFFER)
            .descriptor_count(uniform),
        vk::DescriptorPoolSize::default()
            .ty(vk::DescriptorType::STORAGE_BUFFER)
            .descriptor_count(storage),
    ];
    let layouts = [layout];
    // SAFETY: the caller guarantees a valid device and layout; the create infos point at
    // locals alive across the calls.
    unsafe {
        let pool = device
            .create_descriptor_pool(
                &vk::DescriptorPoolCreateInfo::default()
                    .max_sets(1)
                    .pool_sizes(&sizes),
                None,
            )
            .map_err(vk_err(format!("creating the {what}descriptor pool")))?;
        let set = device
            .allocate_descriptor_sets(
                &vk::DescriptorSetAllocateInfo::default()
                    .descriptor_pool(pool)
                    .set_layouts(&layouts),
            )
            .map_err(|e| {
                device.destroy_descriptor_pool(pool, None);
                vk_err(format!("allocating the {what}descriptor set"))(e)
            })?[0];
        Ok((pool, set))
    }
}

/// A descriptor set layout of one buffer per binding: (binding, type, stages) each; `what`
/// prefixes the object's name in errors.
///
/// # Safety
/// `device` must be valid.
pub(crate) unsafe fn set_layout(
    device: &ash::Device,
    bindings: &[(u32, vk::DescriptorType, vk::ShaderStageFlags)],
    what: &str,
) -> Result<vk::DescriptorSetLayout> {
    let bindings: Vec<_> = bindings
        .iter()
        .map(|&(binding, ty, stages)| {
            vk::DescriptorSetLayoutBinding::default()
                .binding(binding)
                .descriptor_type(ty)
                .descriptor_count(1)
                .stage_flags(stages)
        })
        .collect();
    // SAFETY: the caller guarantees a valid device; the create info points at a local alive
    // across the call.
    unsafe {
        device
            .create_descriptor_set_layout(
                &vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings),
                None,
            )
            .map_err(vk_err(format!("creating the {what}descriptor set layout")))
    }
}

/// A pipeline layout of one descriptor set and one push-constant range of `push_bytes` for
/// `stages`; `what` prefixes the object's name in errors.
///
/// # Safety
/// `device` must be valid and `set_layout` created from it.
pub(crate) unsafe fn pipeline_layout(
    device: &ash::Device,
    set_layout: vk::DescriptorSetLayout,
    stages: vk::ShaderStageFlags,
    push_bytes: u32,
    what: &str,
) -> Result<vk::PipelineLayout> {
    let ranges = [vk::PushConstantRange::default()
        .stage_flags(stages)
        .offset(0)
        .size(push_bytes)];
    let set_layouts = [set_layout];
    // SAFETY: the caller guarantees a valid device and set layout; the create info points at
    // locals alive across the call.
    unsafe {
        device
            .create_pipeline_layout(
                &vk::PipelineLayoutCreateInfo::default()
                    .set_layouts(&set_layouts)
                    .push_constant_ranges(&ranges),
                None,
            )
            .map_err(vk_err(format!("creating the {what}pipeline layout")))
    }
}

impl Drop for Pipelines {
    fn drop(&mut self) {
        let device = &self.ctx.device;
        // SAFETY: the renderer waits for the GPU before dropping; null handles are ignored by
        // Vulkan's destroy functions.
        unsafe {
            for p in [
                self.binning,
                self.binning_large,
                self.binning_scan,
                self.indirect,
                self.fill,
                self.fill_multi,
                self.shadow_resolve,
            ] {
                device.destroy_pipeline(p, None);
            }
            for &(vertex, shade) in self.lighting.values() {
                device.destroy_pipeline(vertex, None);
                device.destroy_pipeline(shade, None);
            }
            for &(setup, clip) in self.setups.values() {
                device.destroy_pipeline(setup, None);
                device.destroy_pipeline(clip, None);
            }
            device.destroy_descriptor_pool(self.pool, None);
            device.destroy_pipeline_layout(self.layout, None);
            device.destroy_descriptor_set_layout(self.set_layout, None);
        }
    }
}
