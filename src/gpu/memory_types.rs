//! Which memory type each buffer lives in, decided from the device's memory-property table as
//! plain data, so that the rule is tested against the tables of devices we do not have.
//!
//! The rule: everything the shaders write is in `DEVICE_LOCAL` memory
//! ([`Purpose::DeviceWritten`]); the frame's outputs reach the host through one copy into
//! host-visible memory at the end of the frame ([`Purpose::Readback`]); what the host writes for
//! the shaders ([`Purpose::Upload`]) goes straight into device-local memory where that memory is
//! host visible, else into host memory from which it is copied (staged).  On a unified device
//! (every device-local type host visible: lavapipe, integrated GPUs) neither copy is needed, and
//! [`MemoryTable::unified`] tells the frame to skip them.
//!
//! # Forcing the type in gpu-allocator
//!
//! gpu-allocator 0.28 (`Allocator::allocate` in `src/vulkan/mod.rs`) turns the
//! `MemoryLocation` into property flags (`GpuOnly`: `DEVICE_LOCAL`; `CpuToGpu`: `HOST_VISIBLE |
//! HOST_COHERENT | DEVICE_LOCAL`, then without `DEVICE_LOCAL`; `GpuToCpu`: `HOST_VISIBLE |
//! HOST_COHERENT | HOST_CACHED`, then without `HOST_CACHED`; `Unknown`: none) and takes the
//! *first* memory type, in index order, whose bit is set in `requirements.memory_type_bits` and
//! whose flags contain them.  With `MemoryLocation::Unknown` every type qualifies, so
//! requirements restricted to one bit ([`Choice::restrict`]) allocate from exactly the chosen
//! type.  It maps the memory whenever the type is `HOST_VISIBLE`, whatever the location, so
//! host writes and reads work as with `CpuToGpu` and `GpuToCpu`.

use crate::{Error, Result};
use ash::vk;

/// What a buffer is for, which decides its memory type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Purpose {
    /// Written by shaders (and read by them or copied out): device-local memory, in the largest
    /// device-local heap.
    DeviceWritten,
    /// Written by the host, read by shaders.
    Upload,
    /// Written on the device (by a copy), read by the host.
    Readback,
}

/// One memory type of the device: its property flags and the heap it allocates from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct MemoryType {
    /// `VkMemoryType::propertyFlags`.
    pub(crate) flags: vk::MemoryPropertyFlags,
    /// `VkMemoryType::heapIndex`.
    pub(crate) heap: u32,
}

/// One memory heap of the device.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct MemoryHeap {
    /// Size in bytes.
    pub(crate) size: u64,
    /// `VK_MEMORY_HEAP_DEVICE_LOCAL_BIT`.
    pub(crate) device_local: bool,
}

/// The device's memory types and heaps: `VkPhysicalDeviceMemoryProperties` as plain data.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct MemoryTable {
    types: Vec<MemoryType>,
    heaps: Vec<MemoryHeap>,
}

/// The memory type chosen for one buffer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Choice {
    /// Index of the memory type.
    pub(crate) index: u32,
    /// Its property flags.
    pub(crate) flags: vk::MemoryPropertyFlags,
    /// The memory is not device local, so the data passes through a copy between it and a
    /// [`Purpose::DeviceWritten`] buffer: an upload is staged, a read-back is the frame's
    /// final copy.  Always false for [`Purpose::DeviceWritten`].
    pub(crate) needs_staging: bool,
}

impl Choice {
    /// `requirements` restricted to the chosen type: allocated with
    /// `MemoryLocation::Unknown`, gpu-allocator then takes this type and no other (module
    /// docs).
    pub(crate) fn restrict(&self, requirements: vk::MemoryRequirements) -> vk::MemoryRequirements {
        vk::MemoryRequirements {
            memory_type_bits: 1 << self.index,
            ..requirements
        }
    }

    /// The host reads and writes the memory directly, without flushes: on a unified device a
    /// [`Purpose::DeviceWritten`] buffer is read back in place.
    #[cfg(test)]
    pub(crate) fn mapped(&self) -> bool {
        self.flags.contains(HOST_ACCESS)
    }
}

const DEVICE_LOCAL: vk::MemoryPropertyFlags = vk::MemoryPropertyFlags::DEVICE_LOCAL;
/// Mapped and read or written by the host without flushes or invalidations.
const HOST_ACCESS: vk::MemoryPropertyFlags = vk::MemoryPropertyFlags::from_raw(
    vk::MemoryPropertyFlags::HOST_VISIBLE.as_raw()
        | vk::MemoryPropertyFlags::HOST_COHERENT.as_raw(),
);
const HOST_CACHED: vk::MemoryPropertyFlags = vk::MemoryPropertyFlags::HOST_CACHED;

/// Flags that make a type unfit for ordinary buffers: protected memory needs protected queues,
/// lazily allocated memory is for transient attachments, and the AMD device-coherent types are
/// uncached on the device (slow) and need a device extension.
const EXCLUDED: vk::MemoryPropertyFlags = vk::MemoryPropertyFlags::from_raw(
    vk::MemoryPropertyFlags::PROTECTED.as_raw()
        | vk::MemoryPropertyFlags::LAZILY_ALLOCATED.as_raw()
        | vk::MemoryPropertyFlags::DEVICE_COHERENT_AMD.as_raw()
        | vk::MemoryPropertyFlags::DEVICE_UNCACHED_AMD.as_raw(),
);

/// An upload goes straight into a host-visible device-local type whose heap is smaller than the
/// largest device-local heap (a discrete GPU's 256 MiB BAR window, without resizable BAR) only
/// if it is at most this fraction of that heap: the window is small and shared with the driver,
/// so only the small per-frame buffers (uniforms, objects, lights) belong there, and bulk
/// geometry is staged.
const BAR_SMALL_DIVISOR: u64 = 16;

impl MemoryTable {
    /// A table from its types and heaps, in `VkPhysicalDeviceMemoryProperties` order.
    #[cfg(test)]
    pub(crate) fn new(types: Vec<MemoryType>, heaps: Vec<MemoryHeap>) -> Self {
        MemoryTable { types, heaps }
    }

    /// The table of a physical device.
    pub(crate) fn from_properties(props: &vk::PhysicalDeviceMemoryProperties) -> Self {
        MemoryTable {
            types: props
                .memory_types_as_slice()
                .iter()
                .map(|t| MemoryType {
                    flags: t.property_flags,
                    heap: t.heap_index,
                })
                .collect(),
            heaps: props
                .memory_heaps_as_slice()
                .iter()
                .map(|h| MemoryHeap {
                    size: h.size,
                    device_local: h.flags.contains(vk::MemoryHeapFlags::DEVICE_LOCAL),
                })
                .collect(),
        }
    }

    /// Every device-local type (there is at least one) is host visible and coherent: the host
    /// reads and writes what the shaders use directly, so a frame needs neither staged uploads
    /// nor a final copy (lavapipe, integrated GPUs).
    pub(crate) fn unified(&self) -> bool {
        let mut device_local = self
            .usable()
            .filter(|(_, t)| t.flags.contains(DEVICE_LOCAL))
            .peekable();
        device_local.peek().is_some() && device_local.all(|(_, t)| t.flags.contains(HOST_ACCESS))
    }

    /// The memory type for a buffer of `requirements` (its size and `memory_type_bits`) used
    /// for `purpose`:
    /// - [`Purpose::DeviceWritten`]: a device-local type in the largest device-local heap,
    ///   preferring one that is not host visible (so that a resizable BAR's mappable window is
    ///   left to uploads);
    /// - [`Purpose::Upload`]: a host-visible, coherent, device-local type if its heap is as large
    ///   as the largest device-local heap (unified memory, resizable BAR) or the buffer is small
    ///   for it (a 256 MiB BAR window); else a host-visible, coherent type, preferring one not
    ///   host cached (write-combined), with `needs_staging`;
    /// - [`Purpose::Readback`]: a host-visible, coherent type, preferring host cached (reads
    ///   from uncached memory are slow); device-local only where that is all there is or on a
    ///   unified device, where the shaders' buffer itself is read.
    ///
    /// Among equals the lowest index wins (Vulkan lists the faster of two otherwise equal types
    /// first).  A purpose no allowed type serves is an [`Error::Memory`] naming it and the
    /// allowed types.
    pub(crate) fn choose(
        &self,
        purpose: Purpose,
        requirements: &vk::MemoryRequirements,
    ) -> Result<Choice> {
        let allowed = |i: usize| requirements.memory_type_bits & (1 << i) != 0;
        let candidates = || self.usable().filter(|&(i, _)| allowed(i));
        let largest_device_heap = self
            .heaps
            .iter()
            .filter(|h| h.device_local)
            .map(|h| h.size)
            .max()
            .unwrap_or(0);
        let heap_size = |t: &MemoryType| self.heaps.get(t.heap as usize).map_or(0, |h| h.size);
        // Lower keys are better; min_by_key keeps the first (lowest index) of equal keys.
        let best = match purpose {
            Purpose::DeviceWritten => candidates()
                .filter(|(_, t)| t.flags.contains(DEVICE_LOCAL))
                .min_by_key(|(_, t)| {
                    (
                        std::cmp::Reverse(heap_size(t)),
                        t.flags.contains(vk::MemoryPropertyFlags::HOST_VISIBLE),
                    )
                }),
            Purpose::Upload => candidates()
                .filter(|(_, t)| {
                    t.flags.contains(DEVICE_LOCAL | HOST_ACCESS)
                        && (heap_size(t) >= largest_device_heap
                            || requirements.size <= heap_size(t) / BAR_SMALL_DIVISOR)
                })
                .min_by_key(|(_, t)| t.flags.contains(HOST_CACHED))
                .or_else(|| {
                    candidates()
                        .filter(|(_, t)| t.flags.contains(HOST_ACCESS))
                        .min_by_key(|(_, t)| {
                            (
                                t.flags.contains(DEVICE_LOCAL),
                                t.flags.contains(HOST_CACHED),
                            )
                        })
                }),
            Purpose::Readback => {
                let unified = self.unified();
                candidates()
                    .filter(|(_, t)| t.flags.contains(HOST_ACCESS))
                    .min_by_key(|(_, t)| {
                        (
                            !unified && t.flags.contains(DEVICE_LOCAL),
                            !t.flags.contains(HOST_CACHED),
                        )
                    })
            }
        };
        let Some((index, t)) = best else {
            return Err(Error::Memory {
                context: format!("a buffer for {purpose:?}"),
                message: format!(
                    "no memory type among those the buffer allows ({}) serves it; the \
                     device's types are {}",
                    self.describe(requirements.memory_type_bits),
                    self.describe(u32::MAX),
                ),
            });
        };
        Ok(Choice {
            index: index as u32,
            flags: t.flags,
            needs_staging: purpose != Purpose::DeviceWritten && !t.flags.contains(DEVICE_LOCAL),
        })
    }

    /// The types fit for buffers, with their indices.
    fn usable(&self) -> impl Iterator<Item = (usize, &MemoryType)> + '_ {
        self.types
            .iter()
            .enumerate()
            .filter(|(_, t)| !t.flags.intersects(EXCLUDED))
    }

    /// The types among `bits` with their flags and heaps, for error messages.
    fn describe(&self, bits: u32) -> String {
        let list: Vec<String> = self
            .types
            .iter()
            .enumerate()
            .filter(|&(i, _)| i < 32 && bits & (1 << i) != 0)
            .map(|(i, t)| format!("{i}: {:?} in heap {}", t.flags, t.heap))
            .collect();
        if list.is_empty() {
            "none".into()
        } else {
            list.join(", ")
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use vk::MemoryPropertyFlags as F;

    const GIB: u64 = 1 << 30;
    const MIB: u64 = 1 << 20;
    const HV: F = F::HOST_VISIBLE;
    const HC: F = F::HOST_COHERENT;
    const CACHED: F = F::HOST_CACHED;
    const DL: F = F::DEVICE_LOCAL;

    fn table(types: &[(F, u32)], heaps: &[(u64, bool)]) -> MemoryTable {
        MemoryTable::new(
            types
                .iter()
                .map(|&(flags, heap)| MemoryType { flags, heap })
                .collect(),
            heaps
                .iter()
                .map(|&(size, device_local)| MemoryHeap { size, device_local })
                .collect(),
        )
    }

    /// A discrete NVIDIA GPU without resizable BAR, as its driver reports it: a typeless
    /// entry, the device heap's types, the host heap's uncached and cached types, and the
    /// 256 MiB BAR window, a device-local heap of its own.
    fn discrete() -> MemoryTable {
        table(
            &[
                (F::empty(), 1),
                (DL, 0),
                (DL, 0),
                (HV | HC, 1),
                (HV | HC | CACHED, 1),
                (DL | HV | HC, 2),
            ],
            &[(24 * GIB, true), (64 * GIB, false), (256 * MIB, true)],
        )
    }

    /// The same GPU with resizable BAR: the whole device heap is mappable.
    fn discrete_rebar() -> MemoryTable {
        table(
            &[
                (F::empty(), 1),
                (DL, 0),
                (HV | HC, 1),
                (HV | HC | CACHED, 1),
                (DL | HV | HC, 0),
            ],
            &[(24 * GIB, true), (64 * GIB, false)],
        )
    }

    /// An Intel integrated GPU (Mesa's ANV): one heap, the host's memory, every type device
    /// local and host visible.
    fn integrated() -> MemoryTable {
        table(
            &[(DL | HV | HC, 0), (DL | HV | HC | CACHED, 0)],
            &[(12 * GIB, true)],
        )
    }

    /// lavapipe (Mesa 22.3, llvmpipe), as `vkGetPhysicalDeviceMemoryProperties` reports it
    /// here: one 2 GiB heap and one type.
    fn lavapipe() -> MemoryTable {
        table(&[(DL | HV | HC | CACHED, 0)], &[(2 * GIB, true)])
    }

    fn req(size: u64, memory_type_bits: u32) -> vk::MemoryRequirements {
        vk::MemoryRequirements {
            size,
            alignment: 256,
            memory_type_bits,
        }
    }

    fn pick(t: &MemoryTable, purpose: Purpose, size: u64, bits: u32) -> (u32, bool) {
        let c = t.choose(purpose, &req(size, bits)).unwrap();
        assert_ne!(
            c.flags & (HV | HC),
            HV,
            "{c:?}: host visible but not coherent"
        );
        (c.index, c.needs_staging)
    }

    const ALL: u32 = u32::MAX;

    #[test]
    fn discrete_gpu_keeps_shader_data_on_the_device_and_stages_bulk_uploads() {
        let t = discrete();
        assert!(!t.unified());
        // The big device heap, not the BAR window.
        assert_eq!(pick(&t, Purpose::DeviceWritten, 512 * MIB, ALL), (1, false));
        let shaders = t.choose(Purpose::DeviceWritten, &req(MIB, ALL)).unwrap();
        assert!(!shaders.mapped());
        // Small uploads go through the BAR window, directly.
        assert_eq!(pick(&t, Purpose::Upload, 64 * 1024, ALL), (5, false));
        assert_eq!(pick(&t, Purpose::Upload, 16 * MIB, ALL), (5, false));
        // Bulk geometry is written to uncached (write-combined) host memory and staged.
        assert_eq!(pick(&t, Purpose::Upload, 16 * MIB + 1, ALL), (3, true));
        assert_eq!(pick(&t, Purpose::Upload, 200 * MIB, ALL), (3, true));
        // Outputs are copied into cached host memory.
        assert_eq!(pick(&t, Purpose::Readback, 8 * MIB, ALL), (4, true));
    }

    #[test]
    fn resizable_bar_takes_uploads_of_any_size_directly() {
        let t = discrete_rebar();
        assert!(!t.unified());
        // Same heap either way: the type that is not host visible.
        assert_eq!(pick(&t, Purpose::DeviceWritten, GIB, ALL), (1, false));
        assert_eq!(pick(&t, Purpose::Upload, 2 * GIB, ALL), (4, false));
        assert_eq!(pick(&t, Purpose::Readback, GIB, ALL), (3, true));
    }

    #[test]
    fn integrated_gpu_needs_no_copies() {
        let t = integrated();
        assert!(t.unified());
        assert_eq!(pick(&t, Purpose::DeviceWritten, GIB, ALL), (0, false));
        // Write-combined for the host's writes, cached for its reads.
        assert_eq!(pick(&t, Purpose::Upload, GIB, ALL), (0, false));
        assert_eq!(pick(&t, Purpose::Readback, GIB, ALL), (1, false));
    }

    #[test]
    fn lavapipe_needs_no_copies() {
        let t = lavapipe();
        assert!(t.unified());
        for purpose in [Purpose::DeviceWritten, Purpose::Upload, Purpose::Readback] {
            assert_eq!(pick(&t, purpose, 64 * MIB, 1), (0, false), "{purpose:?}");
        }
        let shaders = t.choose(Purpose::DeviceWritten, &req(MIB, 1)).unwrap();
        assert!(shaders.mapped());
    }

    #[test]
    fn memory_type_bits_are_honoured() {
        let t = discrete();
        // Without the device heap's types only the BAR window is device local.
        assert_eq!(pick(&t, Purpose::DeviceWritten, MIB, !0b110), (5, false));
        // Without the BAR window even a small upload is staged.
        assert_eq!(pick(&t, Purpose::Upload, 4096, !(1 << 5)), (3, true));
        // Without the cached type the read-back takes the uncached one.
        assert_eq!(pick(&t, Purpose::Readback, 4096, !(1 << 4)), (3, true));
        // Of two equal types the first allowed one.
        assert_eq!(pick(&t, Purpose::DeviceWritten, MIB, !0b10), (2, false));
        // A restricted request allocates from the chosen type alone.
        let c = t.choose(Purpose::Upload, &req(4096, ALL)).unwrap();
        let forced = c.restrict(req(4096, ALL));
        assert_eq!(forced.memory_type_bits, 1 << 5);
        assert_eq!((forced.size, forced.alignment), (4096, 256));
    }

    #[test]
    fn unsuitable_types_are_an_error_naming_them() {
        let t = discrete();
        // Host memory only: nothing device local for the shaders' buffers.
        let err = t
            .choose(Purpose::DeviceWritten, &req(MIB, 0b11000))
            .unwrap_err();
        let text = err.to_string();
        assert!(matches!(err, Error::Memory { .. }), "{err:?}");
        assert!(text.contains("DeviceWritten"), "{text}");
        assert!(
            text.contains("3: HOST_VISIBLE | HOST_COHERENT in heap 1"),
            "{text}"
        );
        // No type at all, or only the typeless entry.
        for bits in [0, 1] {
            for purpose in [Purpose::Upload, Purpose::Readback] {
                assert!(t.choose(purpose, &req(MIB, bits)).is_err(), "{purpose:?}");
            }
        }
        // Host visible but not coherent cannot be written or read without flushes.
        let incoherent = table(&[(DL, 0), (HV | CACHED, 1)], &[(GIB, true), (GIB, false)]);
        assert!(incoherent
            .choose(Purpose::Readback, &req(MIB, ALL))
            .is_err());
        assert!(incoherent.choose(Purpose::Upload, &req(MIB, ALL)).is_err());
    }

    #[test]
    fn special_purpose_types_are_never_chosen() {
        // An AMD table's device-coherent twins and a protected type, listed before the plain
        // types, are skipped.
        let t = table(
            &[
                (DL | F::PROTECTED, 0),
                (DL | F::DEVICE_COHERENT_AMD | F::DEVICE_UNCACHED_AMD, 0),
                (DL, 0),
                (HV | HC | F::DEVICE_COHERENT_AMD, 1),
                (HV | HC, 1),
                (HV | HC | CACHED, 1),
            ],
            &[(16 * GIB, true), (32 * GIB, false)],
        );
        assert_eq!(pick(&t, Purpose::DeviceWritten, MIB, ALL), (2, false));
        assert_eq!(pick(&t, Purpose::Upload, MIB, ALL), (4, true));
        assert_eq!(pick(&t, Purpose::Readback, MIB, ALL), (5, true));
        // Only device-local type is protected: nothing usable, so not unified either.
        let protected = table(&[(DL | HV | HC | F::PROTECTED, 0)], &[(GIB, true)]);
        assert!(!protected.unified());
    }

    #[test]
    fn from_properties_reads_the_device_table() {
        let mut props = vk::PhysicalDeviceMemoryProperties {
            memory_type_count: 1,
            memory_heap_count: 1,
            ..Default::default()
        };
        props.memory_types[0] = vk::MemoryType {
            property_flags: DL | HV | HC | CACHED,
            heap_index: 0,
        };
        props.memory_heaps[0] = vk::MemoryHeap {
            size: 2 * GIB,
            flags: vk::MemoryHeapFlags::DEVICE_LOCAL,
        };
        assert_eq!(MemoryTable::from_properties(&props), lavapipe());
    }
}
