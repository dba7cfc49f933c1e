//! Constants and structs shared with the GLSL shaders.
//!
//! Everything here is generated from one definition, `src/abi_defs.rs`, which build.rs also
//! expands into the GLSL header `abi.glsl`.  The structs are `#[repr(C)]` and
//! [`bytemuck::Pod`], laid out so that std430 and std140 agree with Rust (checked below at
//! compile time).

/// Rust type of a GLSL type name.
macro_rules! rust_type {
    (uint) => {
        u32
    };
    (int) => {
        i32
    };
    (float) => {
        f32
    };
    (vec4) => {
        [f32; 4]
    };
    (ivec4) => {
        [i32; 4]
    };
    (uvec4) => {
        [u32; 4]
    };
    (mat4) => {
        [[f32; 4]; 4]
    };
    (uint64_t) => {
        u64
    };
}

/// Base alignment of a GLSL type in std430.
macro_rules! glsl_align {
    (uint) => {
        4
    };
    (int) => {
        4
    };
    (float) => {
        4
    };
    (vec4) => {
        16
    };
    (ivec4) => {
        16
    };
    (uvec4) => {
        16
    };
    (mat4) => {
        16
    };
    (uint64_t) => {
        8
    };
}

macro_rules! emit_rust {
    (
        consts { $( $(#[doc = $cdoc:literal])* $cname:ident : $cty:ident = $cval:expr; )* }
        structs { $(
            $(#[doc = $sdoc:literal])*
            struct $sname:ident { $( $(#[doc = $fdoc:literal])* $fname:ident : $fty:ident ),* $(,)? }
        )* }
    ) => {
        $( $(#[doc = $cdoc])* pub const $cname: $cty = $cval; )*
        $(
            $(#[doc = $sdoc])*
            #[repr(C)]
            #[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
            pub struct $sname { $( $(#[doc = $fdoc])* pub $fname: rust_type!($fty), )* }
            const _: () = {
                assert!(core::mem::size_of::<$sname>() % 16 == 0, "struct size must be a multiple of 16");
                $( assert!(core::mem::offset_of!($sname, $fname) % glsl_align!($fty) == 0, "misaligned field"); )*
            };
        )*
    };
}

include!("abi_defs.rs");
with_abi!(emit_rust);

const _: () = assert!(SUBPIXEL_ONE == 1 << SUBPIXEL_BITS);
