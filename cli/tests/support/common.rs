//! What the command line's tests share with the library's (tests/common/ there): a renderer
//! with the validation layer on.

use fiatlux::gpu::{Context, GpuRenderer};
use std::sync::Arc;

/// A compute-path renderer on a Vulkan context of its own with the validation layer on,
/// whatever the environment says: any validation message makes a render return an error,
/// which fails the test.
pub fn gpu() -> GpuRenderer {
    let ctx =
        Context::with_validation(true).expect("Vulkan with validation (run scripts/setup.sh)");
    GpuRenderer::with_context(Arc::new(ctx)).expect("GPU renderer")
}
