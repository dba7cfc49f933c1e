//! The Vulkan instance, device, queue and allocator: the only place that creates them.

use super::memory_types::MemoryTable;
use crate::{Error, Result};
use ash::vk;
use gpu_allocator::vulkan::{Allocator, AllocatorCreateDesc};
use std::ffi::{c_void, CStr, CString};
use std::mem::ManuallyDrop;
use std::sync::Mutex;

/// Environment variable that turns the validation layer and a debug messenger on.
pub const VALIDATE_ENV: &str = "FIATLUX_VALIDATE";
/// Environment variable that picks a device: an index into the device list, or a substring
/// of the device name (case-insensitive).
pub const DEVICE_ENV: &str = "FIATLUX_DEVICE";

const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";

/// Wraps a `vk::Result` with what was being done.
pub(crate) fn vk_err(context: impl Into<String>) -> impl FnOnce(vk::Result) -> Error {
    let context = context.into();
    move |result| Error::Vulkan { context, result }
}

/// What the chosen device is and what it allows.
#[derive(Clone, Debug)]
pub struct DeviceInfo {
    /// Device name as the driver reports it.
    pub name: String,
    /// Discrete, integrated, virtual or CPU.
    pub device_type: String,
    /// Largest viewport side the device supports (also bounded by MAX_VIEWPORT).
    pub max_viewport: u32,
    /// Largest storage buffer binding, in bytes.
    pub max_storage_buffer_range: u64,
    /// Largest single memory allocation, in bytes (maxMemoryAllocationSize): the bound on a
    /// buffer reached by device address.
    pub max_allocation: u64,
    /// Size of the largest device-local memory heap, in bytes: what a frame's buffers must fit.
    pub device_memory: u64,
    /// Whether every device-local memory type is also host visible and coherent (a CPU
    /// device, an integrated GPU): the host then reads the frame's outputs in place, with no
    /// copy.
    pub unified_memory: bool,
    /// Nanoseconds per timestamp tick.
    pub timestamp_period_ns: f64,
    /// Whether the compute queue supports timestamps.
    pub timestamps: bool,
}

/// Instance, device, queue, allocator and command pool.  Dropping it waits for the device and
/// destroys everything in reverse order of creation.
pub struct Context {
    _entry: ash::Entry,
    pub(crate) instance: ash::Instance,
    debug: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    // Boxed so its address, handed to the messenger as user data, never moves.
    messages: Option<Box<Mutex<Vec<String>>>>,
    pub(crate) device: ash::Device,
    pub(crate) queue: vk::Queue,
    pub(crate) command_pool: vk::CommandPool,
    pub(crate) allocator: ManuallyDrop<Mutex<Allocator>>,
    /// The chosen device.
    pub info: DeviceInfo,
    /// The device's memory types, from which every allocation's type is chosen.
    pub(crate) memory_types: MemoryTable,
}

unsafe extern "system" fn debug_callback(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    _types: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user: *mut c_void,
) -> vk::Bool32 {
    // SAFETY: the loader passes a valid callback data pointer for the duration of the call,
    // and `user` is the Mutex boxed in Context, alive until the messenger is destroyed.
    let message = unsafe {
        let d = &*data;
        if d.p_message.is_null() {
            String::from("(no message)")
        } else {
            CStr::from_ptr(d.p_message).to_string_lossy().into_owned()
        }
    };
    let line = format!("[{severity:?}] {message}");
    eprintln!("vulkan: {line}");
    let sink = unsafe { &*(user as *const Mutex<Vec<String>>) };
    if let Ok(mut v) = sink.lock() {
        v.push(line);
    }
    vk::FALSE
}

fn type_rank(t: vk::PhysicalDeviceType) -> u32 {
    match t {
        vk::PhysicalDeviceType::DISCRETE_GPU => 0,
        vk::PhysicalDeviceType::INTEGRATED_GPU => 1,
        vk::PhysicalDeviceType::VIRTUAL_GPU => 2,
        vk::PhysicalDeviceType::CPU => 3,
        _ => 4,
    }
}

impl Context {
    /// Creates the context.  Validation is on when `FIATLUX_VALIDATE=1`.
    pub fn new() -> Result<Self> {
        let validate = std::env::var(VALIDATE_ENV)
            .map(|v| v == "1")
            .unwrap_or(false);
        Self::with_validation(validate)
    }

    /// Creates the context with validation explicitly on or off.
    pub fn with_validation(validate: bool) -> Result<Self> {
        // SAFETY: loading the Vulkan loader library runs its initialisers; libvulkan is a
        // well-behaved shared library and nothing else in the process depends on it.
        let entry = unsafe { ash::Entry::load() }.map_err(|e| {
            Error::VulkanUnavailable(format!(
                "cannot load the Vulkan loader ({e}); install the packages libvulkan1 and \
                 mesa-vulkan-drivers (scripts/setup.sh does)"
            ))
        })?;

        let app_name = CString::new("fiatlux").unwrap();
        let app = vk::ApplicationInfo::default()
            .application_name(&app_name)
            .api_version(vk::API_VERSION_1_2);
        let mut layers = Vec::new();
        let mut extensions = Vec::new();
        if validate {
            // SAFETY: plain enumeration call on a loaded entry.
            let available = unsafe { entry.enumerate_instance_layer_properties() }
                .map_err(vk_err("enumerating instance layers"))?;
            let found = available
                .iter()
                .any(|l| l.layer_name_as_c_str().ok() == Some(VALIDATION_LAYER));
            if !found {
                return Err(Error::VulkanUnavailable(
                    "FIATLUX_VALIDATE=1 but VK_LAYER_KHRONOS_validation is not installed; \
                     install the package vulkan-validationlayers"
                        .into(),
                ));
            }
            layers.push(VALIDATION_LAYER.as_ptr());
            extensions.push(ash::ext::debug_utils::NAME.as_ptr());
        }
        // Synchronization validation rides along with the validation layer.
        let enables = [vk::ValidationFeatureEnableEXT::SYNCHRONIZATION_VALIDATION];
        let mut features =
            vk::ValidationFeaturesEXT::default().enabled_validation_features(&enables);
        let mut create = vk::InstanceCreateInfo::default()
            .application_info(&app)
            .enabled_layer_names(&layers)
            .enabled_extension_names(&extensions);
        if validate {
            create = create.push_next(&mut features);
        }
        // SAFETY: every pointer in `create` refers to locals alive across the call.
        let instance = unsafe { entry.create_instance(&create, None) }.map_err(|e| {
            if e == vk::Result::ERROR_INCOMPATIBLE_DRIVER {
                Error::VulkanUnavailable(
                    "no Vulkan 1.2 driver found; install mesa-vulkan-drivers (lavapipe) or a GPU driver"
                        .into(),
                )
            } else {
                vk_err("creating the Vulkan instance")(e)
            }
        })?;

        let mut messages = None;
        let mut debug = None;
        if validate {
            let sink: Box<Mutex<Vec<String>>> = Box::new(Mutex::new(Vec::new()));
            let loader = ash::ext::debug_utils::Instance::new(&entry, &instance);
            let info = vk::DebugUtilsMessengerCreateInfoEXT::default()
                .message_severity(
                    vk::DebugUtilsMessageSeverityFlagsEXT::WARNING
                        | vk::DebugUtilsMessageSeverityFlagsEXT::ERROR,
                )
                .message_type(
                    vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                        | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                        | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
                )
                .pfn_user_callback(Some(debug_callback))
                .user_data(&*sink as *const Mutex<Vec<String>> as *mut c_void);
            // SAFETY: `sink` is boxed and kept in the context until after the messenger is
            // destroyed, so the user-data pointer stays valid.
            let messenger = unsafe { loader.create_debug_utils_messenger(&info, None) }
                .map_err(vk_err("creating the debug messenger"))?;
            debug = Some((loader, messenger));
            messages = Some(sink);
        }

        match Self::pick_device(&instance) {
            Ok((physical, family, info)) => {
                Self::finish(entry, instance, debug, messages, physical, family, info)
            }
            Err(e) => {
                // SAFETY: nothing else was created from the instance but the messenger.
                unsafe {
                    if let Some((loader, m)) = debug {
                        loader.destroy_debug_utils_messenger(m, None);
                    }
                    instance.destroy_instance(None);
                }
                Err(e)
            }
        }
    }

    fn pick_device(instance: &ash::Instance) -> Result<(vk::PhysicalDevice, u32, DeviceInfo)> {
        // SAFETY: enumeration on a valid instance.
        let devices = unsafe { instance.enumerate_physical_devices() }
            .map_err(vk_err("enumerating physical devices"))?;
        struct Candidate {
            physical: vk::PhysicalDevice,
            family: u32,
            info: DeviceInfo,
            rank: u32,
            problem: Option<String>,
        }
        let mut candidates = Vec::new();
        for physical in devices {
            // SAFETY: queries on a physical device handle returned by the instance.
            let (props, families) = unsafe {
                (
                    instance.get_physical_device_properties(physical),
                    instance.get_physical_device_queue_family_properties(physical),
                )
            };
            let name = props
                .device_name_as_c_str()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            let mut v12 = vk::PhysicalDeviceVulkan12Features::default();
            let mut f2 = vk::PhysicalDeviceFeatures2::default().push_next(&mut v12);
            // SAFETY: f2 chains only v12, both alive across the call.
            unsafe { instance.get_physical_device_features2(physical, &mut f2) };
            let mut subgroup = vk::PhysicalDeviceSubgroupProperties::default();
            let mut p2 = vk::PhysicalDeviceProperties2::default().push_next(&mut subgroup);
            // SAFETY: p2 chains only `subgroup`, both alive across the call.
            unsafe { instance.get_physical_device_properties2(physical, &mut p2) };
            // The counters are summed per subgroup before one atomic (setup, shade).
            let subgroups = subgroup
                .supported_stages
                .contains(vk::ShaderStageFlags::COMPUTE)
                && subgroup.supported_operations.contains(
                    vk::SubgroupFeatureFlags::BASIC
                        | vk::SubgroupFeatureFlags::ARITHMETIC
                        | vk::SubgroupFeatureFlags::BALLOT,
                );
            let mut v11 = vk::PhysicalDeviceVulkan11Properties::default();
            let mut p2 = vk::PhysicalDeviceProperties2::default().push_next(&mut v11);
            // SAFETY: p2 chains only `v11`, both alive across the call.
            unsafe { instance.get_physical_device_properties2(physical, &mut p2) };
            // SAFETY: a plain query on an enumerated physical device.
            let memory = unsafe { instance.get_physical_device_memory_properties(physical) };
            let device_memory = memory.memory_heaps[..memory.memory_heap_count as usize]
                .iter()
                .filter(|h| h.flags.contains(vk::MemoryHeapFlags::DEVICE_LOCAL))
                .map(|h| h.size)
                .max()
                .unwrap_or(0);
            let unified_memory = memory.memory_types[..memory.memory_type_count as usize]
                .iter()
                .filter(|t| {
                    t.property_flags
                        .contains(vk::MemoryPropertyFlags::DEVICE_LOCAL)
                })
                .all(|t| {
                    t.property_flags
                        .contains(vk::MemoryPropertyFlags::HOST_VISIBLE)
                });
            let int64 = f2.features.shader_int64 == vk::TRUE;
            let addresses = v12.buffer_device_address == vk::TRUE;
            let atomics = v12.shader_buffer_int64_atomics == vk::TRUE;
            let scalar_layout = v12.scalar_block_layout == vk::TRUE;
            let family = families
                .iter()
                .position(|f| f.queue_flags.contains(vk::QueueFlags::COMPUTE));
            let problem = if props.api_version < vk::API_VERSION_1_2 {
                Some("does not support Vulkan 1.2".to_string())
            } else if !int64 {
                Some("lacks the shaderInt64 feature".to_string())
            } else if !atomics {
                Some("lacks the shaderBufferInt64Atomics feature".to_string())
            } else if !addresses {
                Some("lacks the bufferDeviceAddress feature".to_string())
            } else if !scalar_layout {
                Some("lacks the scalarBlockLayout feature".to_string())
            } else if !subgroups {
                Some("lacks subgroup arithmetic and ballot in compute shaders".to_string())
            } else if family.is_none() {
                Some("has no compute queue".to_string())
            } else {
                None
            };
            let family = family.unwrap_or(0) as u32;
            let limits = props.limits;
            let info = DeviceInfo {
                name,
                device_type: format!("{:?}", props.device_type),
                max_viewport: limits.max_viewport_dimensions[0]
                    .min(limits.max_viewport_dimensions[1]),
                max_storage_buffer_range: limits.max_storage_buffer_range as u64,
                max_allocation: v11.max_memory_allocation_size,
                device_memory,
                unified_memory,
                timestamp_period_ns: limits.timestamp_period as f64,
                timestamps: limits.timestamp_compute_and_graphics == vk::TRUE
                    && families
                        .get(family as usize)
                        .is_some_and(|f| f.timestamp_valid_bits >= 32),
            };
            candidates.push(Candidate {
                physical,
                family,
                info,
                rank: type_rank(props.device_type),
                problem,
            });
        }
        if candidates.is_empty() {
            return Err(Error::VulkanUnavailable(
                "no Vulkan device found; install mesa-vulkan-drivers for the lavapipe CPU device"
                    .into(),
            ));
        }
        let chosen = match std::env::var(DEVICE_ENV) {
            Ok(want) if !want.is_empty() => {
                let idx = match want.parse::<usize>() {
                    Ok(i) => (i < candidates.len()).then_some(i),
                    Err(_) => candidates
                        .iter()
                        .position(|c| c.info.name.to_lowercase().contains(&want.to_lowercase())),
                };
                let names: Vec<_> = candidates.iter().map(|c| c.info.name.clone()).collect();
                idx.ok_or_else(|| {
                    Error::VulkanUnavailable(format!(
                        "{DEVICE_ENV}={want} matches no device; devices: {names:?}"
                    ))
                })?
            }
            _ => {
                let best = candidates
                    .iter()
                    .enumerate()
                    .filter(|(_, c)| c.problem.is_none())
                    .min_by_key(|(i, c)| (c.rank, *i));
                match best {
                    Some((i, _)) => i,
                    None => {
                        let why: Vec<_> = candidates
                            .iter()
                            .map(|c| {
                                format!("{} {}", c.info.name, c.problem.as_deref().unwrap_or(""))
                            })
                            .collect();
                        return Err(Error::VulkanUnavailable(format!(
                            "no device has what fiatlux needs: {}",
                            why.join("; ")
                        )));
                    }
                }
            }
        };
        let c = candidates.swap_remove(chosen);
        if let Some(p) = c.problem {
            return Err(Error::VulkanUnavailable(format!(
                "device {} {p}",
                c.info.name
            )));
        }
        Ok((c.physical, c.family, c.info))
    }

    fn finish(
        entry: ash::Entry,
        instance: ash::Instance,
        debug: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
        messages: Option<Box<Mutex<Vec<String>>>>,
        physical: vk::PhysicalDevice,
        family: u32,
        info: DeviceInfo,
    ) -> Result<Self> {
        // SAFETY: a plain query on the physical device chosen above.
        let memory = unsafe { instance.get_physical_device_memory_properties(physical) };
        let priorities = [1.0f32];
        let queues = [vk::DeviceQueueCreateInfo::default()
            .queue_family_index(family)
            .queue_priorities(&priorities)];
        // The features the shaders use, enabled explicitly: lavapipe runs int64 shaders even
        // without them, but only a validated, conformant setup catches that on other drivers.
        // gl_PrimitiveID in a fragment shader (the native backend's triangle ids) needs the
        // Geometry capability, hence the geometryShader feature where the device has it.
        // SAFETY: a feature query on the physical device chosen above.
        let supported = unsafe { instance.get_physical_device_features(physical) };
        let base = vk::PhysicalDeviceFeatures::default()
            .shader_int64(true)
            .geometry_shader(supported.geometry_shader == vk::TRUE)
            // The native baseline's per-sample shading, where the device has it.
            .sample_rate_shading(supported.sample_rate_shading == vk::TRUE);
        // bufferDeviceAddress: the buffers that grow with the scene are reached by address, so
        // that no binding's range limits a scene (shaders/common.glsl).
        // scalarBlockLayout: shade reads its per-pixel data through views of 32-byte words
        // that need no 32-byte alignment (shaders/shade.comp).
        let mut v12 = vk::PhysicalDeviceVulkan12Features::default()
            .shader_buffer_int64_atomics(true)
            .buffer_device_address(true)
            .scalar_block_layout(true);
        let mut f2 = vk::PhysicalDeviceFeatures2::default()
            .features(base)
            .push_next(&mut v12);
        let create = vk::DeviceCreateInfo::default()
            .queue_create_infos(&queues)
            .push_next(&mut f2);
        // SAFETY: all pointers in `create` refer to locals alive across the call.
        let device = unsafe { instance.create_device(physical, &create, None) }
            .map_err(vk_err("creating the logical device"))?;
        // SAFETY: family/index 0 was requested above.
        let queue = unsafe { device.get_device_queue(family, 0) };
        let pool_info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(family)
            .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
        // SAFETY: valid device and create info.
        let command_pool = unsafe { device.create_command_pool(&pool_info, None) }
            .map_err(vk_err("creating the command pool"))?;
        let allocator = Allocator::new(&AllocatorCreateDesc {
            instance: instance.clone(),
            device: device.clone(),
            physical_device: physical,
            debug_settings: Default::default(),
            buffer_device_address: true,
            allocation_sizes: Default::default(),
        })
        .map_err(|e| Error::Memory {
            context: "allocator".into(),
            message: e.to_string(),
        })?;
        Ok(Context {
            _entry: entry,
            instance,
            debug,
            messages,

            device,
            queue,
            command_pool,
            allocator: ManuallyDrop::new(Mutex::new(allocator)),
            info,
            memory_types: MemoryTable::from_properties(&memory),
        })
    }

    /// Submits the recorded command buffer `cmd`, waits for `fence` at most `timeout`, then
    /// resets the fence.  `what` names the work in errors.
    ///
    /// # Safety
    /// `cmd` must be a fully recorded command buffer of this context's pool, not in use, and
    /// `fence` an unsignalled fence of this device that nothing else waits on.
    pub(crate) unsafe fn submit_and_wait(
        &self,
        cmd: vk::CommandBuffer,
        fence: vk::Fence,
        timeout: std::time::Duration,
        what: &str,
    ) -> Result<()> {
        let cmds = [cmd];
        let submit = vk::SubmitInfo::default().command_buffers(&cmds);
        // SAFETY: the caller guarantees `cmd` and `fence` are valid and idle.
        unsafe {
            self.device
                .queue_submit(self.queue, &[submit], fence)
                .map_err(vk_err(format!("submitting {what}")))?;
            match self
                .device
                .wait_for_fences(&[fence], true, timeout.as_nanos() as u64)
            {
                Ok(()) => {}
                Err(vk::Result::TIMEOUT) => {
                    return Err(Error::Timeout(timeout, format!("waiting for {what}")))
                }
                Err(e) => return Err(vk_err(format!("waiting for {what}"))(e)),
            }
            self.device
                .reset_fences(&[fence])
                .map_err(vk_err(format!("resetting the fence of {what}")))
        }
    }

    /// Begins recording `cmd` for one submission; `what` names the work in errors.
    ///
    /// # Safety
    /// `cmd` must be a command buffer of this context's pool that is not in use.
    pub(crate) unsafe fn begin_one_time(&self, cmd: vk::CommandBuffer, what: &str) -> Result<()> {
        // SAFETY: the caller guarantees `cmd` is valid and idle.
        unsafe {
            self.device
                .begin_command_buffer(
                    cmd,
                    &vk::CommandBufferBeginInfo::default()
                        .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT),
                )
                .map_err(vk_err(format!("beginning {what}")))
        }
    }

    /// Records a global memory barrier: the `src` accesses of the `src` stages before the `dst`
    /// accesses of the `dst` stages.
    ///
    /// # Safety
    /// `cmd` must be a command buffer of this device in the recording state.
    pub(crate) unsafe fn memory_barrier(
        &self,
        cmd: vk::CommandBuffer,
        src: (vk::PipelineStageFlags, vk::AccessFlags),
        dst: (vk::PipelineStageFlags, vk::AccessFlags),
    ) {
        let barrier = vk::MemoryBarrier::default()
            .src_access_mask(src.1)
            .dst_access_mask(dst.1);
        // SAFETY: the caller guarantees `cmd` is recording.
        unsafe {
            self.device.cmd_pipeline_barrier(
                cmd,
                src.0,
                dst.0,
                vk::DependencyFlags::empty(),
                &[barrier],
                &[],
                &[],
            )
        }
    }

    /// Whether the validation layer is on.
    pub fn validating(&self) -> bool {
        self.messages.is_some()
    }

    /// Takes the validation messages gathered since the last call; an error if there are any.
    pub fn check_validation(&self) -> Result<()> {
        let Some(sink) = &self.messages else {
            return Ok(());
        };
        let taken = std::mem::take(&mut *sink.lock().unwrap_or_else(|p| p.into_inner()));
        if taken.is_empty() {
            Ok(())
        } else {
            Err(Error::Validation(taken.join("\n")))
        }
    }
}

impl Drop for Context {
    fn drop(&mut self) {
        // SAFETY: every object created from the device was destroyed by its owner before the
        // context (the renderer holds an Arc<Context> and drops its own objects first); we wait
        // for the device, then destroy in reverse order of creation.
        unsafe {
            let _ = self.device.device_wait_idle();
            ManuallyDrop::drop(&mut self.allocator);
            self.device.destroy_command_pool(self.command_pool, None);
            self.device.destroy_device(None);
            if let Some((loader, m)) = self.debug.take() {
                loader.destroy_debug_utils_messenger(m, None);
            }
            self.instance.destroy_instance(None);
        }
    }
}
