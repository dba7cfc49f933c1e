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
    #[error("Vulkan error in {context}: {result:?}")]
    Vulkan {
        /// What was being done.
        context: String,
        /// The Vulkan result code.
        #[source]
        result: ash::vk::Result,
    },
    /// A fault of fiatlux itself (a broken invariant, such as a buffer of the wrong size or an
    /// embedded shader that does not parse), reported instead of a panic.
    #[error("internal error: {0}")]
    Internal(String),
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
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
}

impl Error {
    /// An [`Error::Io`] for `path`; causes that are not I/O errors themselves (an image
    /// encoder's, a serializer's) are wrapped, keeping them as the source.
    pub fn io(
        path: impl Into<PathBuf>,
        cause: impl Into<Box<dyn std::error::Error + Send + Sync>>,
    ) -> Self {
        let cause = cause.into();
        let source = match cause.downcast::<std::io::Error>() {
            Ok(io) => *io,
            Err(other) => std::io::Error::other(other),
        };
        Error::Io {
            path: path.into(),
            source,
        }
    }
}

/// The library's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;

#[cfg(test)]
mod tests {
    use super::*;
    use std::error::Error as _;

    #[test]
    fn sources_are_kept() {
        let e = Error::Vulkan {
            context: "creating buffer x".into(),
            result: ash::vk::Result::ERROR_OUT_OF_DEVICE_MEMORY,
        };
        assert!(e.to_string().contains("ERROR_OUT_OF_DEVICE_MEMORY"));
        assert!(e.source().is_some());
        let e = Error::io(
            "out.png",
            std::io::Error::new(std::io::ErrorKind::PermissionDenied, "denied"),
        );
        let Error::Io { source, .. } = &e else {
            panic!("not Io: {e}")
        };
        assert_eq!(source.kind(), std::io::ErrorKind::PermissionDenied);
        assert_eq!(e.to_string(), "out.png: denied");
        let e = Error::io("plot.png", "no sweep records");
        assert_eq!(e.to_string(), "plot.png: no sweep records");
    }
}
