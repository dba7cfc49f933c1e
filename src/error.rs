//! The library's error type.

use std::path::PathBuf;

/// Everything that can go wrong in fiatlux.  User input never panics: it ends up here.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A mesh or scene file could not be read or parsed.
    #[error("{path}: {message}")]
    Load {
        /// The file.
        path: PathBuf,
        /// What is wrong with it (with the line where known).
        message: String,
    },
    /// The scene is not renderable (NaN positions, indices out of range, ...).
    #[error("invalid scene: {0}")]
    InvalidScene(String),
    /// The requested image size cannot be rendered.
    #[error("invalid resolution {width}x{height}: {reason}")]
    Resolution {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
        /// Why it was refused.
        reason: String,
    },
    /// No usable Vulkan loader, device or feature.
    #[error("Vulkan unavailable: {0}")]
    VulkanUnavailable(String),
    /// A Vulkan call failed.
    #[error("Vulkan error in {context}: {result}")]
    Vulkan {
        /// What was being done.
        context: String,
        /// The Vulkan result code.
        result: String,
    },
    /// Device memory could not be allocated.
    #[error("device memory allocation failed for {context}: {message}")]
    Memory {
        /// Which buffer.
        context: String,
        /// The allocator's message.
        message: String,
    },
    /// The GPU did not finish within the fence timeout.
    #[error("GPU timed out after {0:?} in {1}")]
    Timeout(std::time::Duration, String),
    /// The validation layer reported a problem (only with FIATLUX_VALIDATE=1).
    #[error("Vulkan validation: {0}")]
    Validation(String),
    /// Writing an output file failed.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        message: String,
    },
}

/// The library's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;
