//! The native baseline's descriptor and pipeline layouts and its graphics pipelines.

use super::{passes::create_render_pass, NativeRenderer};
use crate::abi::*;
use crate::gpu::context::vk_err;
use crate::gpu::pipeline::{pipeline_layout, set_layout, single_set};
use crate::gpu::shaders;
use crate::{Error, Result};
use ash::vk;

impl NativeRenderer {
    /// Creates every Vulkan object of the renderer.  On error the partially filled renderer
    /// is dropped, which destroys only the non-null handles.
    pub(super) fn create_objects(&mut self) -> Result<()> {
        let device = &self.ctx.device;
        let vf = vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT;
        let bindings = [
            (NATIVE_BIND_FRAME, vk::DescriptorType::UNIFORM_BUFFER, vf),
            (NATIVE_BIND_OBJECTS, vk::DescriptorType::STORAGE_BUFFER, vf),
            (
                NATIVE_BIND_MATERIALS,
                vk::DescriptorType::STORAGE_BUFFER,
                vk::ShaderStageFlags::FRAGMENT,
            ),
            (
                NATIVE_BIND_LIGHTS,
                vk::DescriptorType::STORAGE_BUFFER,
                vk::ShaderStageFlags::FRAGMENT,
            ),
        ];
        // SAFETY (this block): plain object creation on a valid device, every create info
        // refers to locals alive across its call; each handle is stored at once so Drop
        // destroys it should a later step fail.
        unsafe {
            self.set_layout = set_layout(device, &bindings, "native ")?;
            self.layout = pipeline_layout(
                device,
                self.set_layout,
                vf,
                std::mem::size_of::<NativePush>() as u32,
                "native ",
            )?;
            (self.pool, self.set) = single_set(device, self.set_layout, 1, 3, "native ")?;
            for ids in [false, true] {
                let pass = create_render_pass(device, ids, 1)?;
                self.render_passes[ids as usize] = pass;
                self.pipelines[ids as usize] =
                    create_pipelines(device, self.layout, pass, ids, SINGLE_SAMPLE)?;
            }
        }
        Ok(())
    }
}

/// One sample per pixel, shaded once.
const SINGLE_SAMPLE: (u32, bool) = (1, false);

/// The two graphics pipelines of a pass (the ids pass with `ids`): culling back faces, and
/// culling nothing; `(samples, per_sample)` as the pass's attachments have them, with sample
/// shading (every sample shaded) when `per_sample`.
pub(super) fn create_pipelines(
    device: &ash::Device,
    layout: vk::PipelineLayout,
    render_pass: vk::RenderPass,
    ids: bool,
    (samples, per_sample): (u32, bool),
) -> Result<(vk::Pipeline, vk::Pipeline)> {
    let read = |name: &str, spirv: &[u8]| {
        ash::util::read_spv(&mut std::io::Cursor::new(spirv))
            .map_err(|e| Error::Internal(format!("the SPIR-V of {name} does not parse: {e}")))
    };
    let vert_code = read("native.vert", shaders::NATIVE_VERT)?;
    let frag_code = if ids {
        read("native_ids.frag", shaders::NATIVE_IDS_FRAG)?
    } else {
        read("native.frag", shaders::NATIVE_FRAG)?
    };
    // SAFETY: the SPIR-V was produced by shaderc at build time for Vulkan 1.2.
    let vert = unsafe {
        device.create_shader_module(
            &vk::ShaderModuleCreateInfo::default().code(&vert_code),
            None,
        )
    }
    .map_err(vk_err("creating the shader module native.vert"))?;
    // SAFETY: as above; the vertex module is destroyed if this fails.
    let frag = match unsafe {
        device.create_shader_module(
            &vk::ShaderModuleCreateInfo::default().code(&frag_code),
            None,
        )
    } {
        Ok(m) => m,
        Err(e) => {
            // SAFETY: the module is not used by anything yet.
            unsafe { device.destroy_shader_module(vert, None) };
            return Err(vk_err("creating the shader module native.frag")(e));
        }
    };
    let stages = [
        vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::VERTEX)
            .module(vert)
            .name(c"main"),
        vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::FRAGMENT)
            .module(frag)
            .name(c"main"),
    ];
    // VertexIn: object-space position at offset 0, normal at 16 (src/abi_defs.rs).
    let vertex_bindings = [vk::VertexInputBindingDescription {
        binding: 0,
        stride: std::mem::size_of::<VertexIn>() as u32,
        input_rate: vk::VertexInputRate::VERTEX,
    }];
    let vertex_attributes = [
        vk::VertexInputAttributeDescription {
            location: 0,
            binding: 0,
            format: vk::Format::R32G32B32_SFLOAT,
            offset: std::mem::offset_of!(VertexIn, px) as u32,
        },
        vk::VertexInputAttributeDescription {
            location: 1,
            binding: 0,
            format: vk::Format::R32G32B32_SFLOAT,
            offset: std::mem::offset_of!(VertexIn, nx) as u32,
        },
    ];
    let vertex_input = vk::PipelineVertexInputStateCreateInfo::default()
        .vertex_binding_descriptions(&vertex_bindings)
        .vertex_attribute_descriptions(&vertex_attributes);
    let assembly = vk::PipelineInputAssemblyStateCreateInfo::default()
        .topology(vk::PrimitiveTopology::TRIANGLE_LIST);
    let viewport = vk::PipelineViewportStateCreateInfo::default()
        .viewport_count(1)
        .scissor_count(1);
    let raster = |cull: vk::CullModeFlags| {
        vk::PipelineRasterizationStateCreateInfo::default()
            // Depth clip on (no clamp): the compute path clips at the near and far planes.
            .depth_clamp_enable(false)
            .polygon_mode(vk::PolygonMode::FILL)
            .cull_mode(cull)
            // Same triangles front-facing as in the contract: see the module docs.
            .front_face(vk::FrontFace::COUNTER_CLOCKWISE)
            .line_width(1.0)
    };
    let raster_cull = raster(vk::CullModeFlags::BACK);
    let raster_none = raster(vk::CullModeFlags::NONE);
    // minSampleShading 1: every sample gets its own fragment shader invocation.
    let multisample = vk::PipelineMultisampleStateCreateInfo::default()
        .rasterization_samples(vk::SampleCountFlags::from_raw(samples))
        .sample_shading_enable(per_sample)
        .min_sample_shading(if per_sample { 1.0 } else { 0.0 });
    let depth = vk::PipelineDepthStencilStateCreateInfo::default()
        .depth_test_enable(true)
        .depth_write_enable(true)
        .depth_compare_op(vk::CompareOp::LESS);
    let blend_attachments = [vk::PipelineColorBlendAttachmentState::default()
        .blend_enable(false)
        .color_write_mask(vk::ColorComponentFlags::RGBA); 2];
    let blend_attachments = &blend_attachments[..if ids { 2 } else { 1 }];
    let blend = vk::PipelineColorBlendStateCreateInfo::default().attachments(blend_attachments);
    let dynamic_states = [vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
    let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
    let base = vk::GraphicsPipelineCreateInfo::default()
        .stages(&stages)
        .vertex_input_state(&vertex_input)
        .input_assembly_state(&assembly)
        .viewport_state(&viewport)
        .multisample_state(&multisample)
        .depth_stencil_state(&depth)
        .color_blend_state(&blend)
        .dynamic_state(&dynamic)
        .layout(layout)
        .render_pass(render_pass)
        .subpass(0);
    let infos = [
        base.rasterization_state(&raster_cull),
        base.rasterization_state(&raster_none),
    ];
    // SAFETY: every create info refers to locals alive across the call; the modules may be
    // destroyed once the pipelines exist.
    let result =
        unsafe { device.create_graphics_pipelines(vk::PipelineCache::null(), &infos, None) };
    // SAFETY: pipeline creation is over; nothing else uses the modules.
    unsafe {
        device.destroy_shader_module(vert, None);
        device.destroy_shader_module(frag, None);
    }
    match result {
        Ok(p) => Ok((p[0], p[1])),
        Err((partial, e)) => {
            for p in partial {
                // SAFETY: unused pipelines (null handles are ignored).
                unsafe { device.destroy_pipeline(p, None) };
            }
            Err(vk_err("creating the native graphics pipelines")(e))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vertex_layout_matches_the_shader() {
        // native.vert reads the position at location 0 and the normal at location 1.
        assert_eq!(std::mem::offset_of!(VertexIn, px), 0);
        assert_eq!(std::mem::offset_of!(VertexIn, nx), 16);
        assert_eq!(std::mem::size_of::<VertexIn>(), 32);
    }
}
