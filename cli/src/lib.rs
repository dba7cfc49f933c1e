//! The `fiatlux` command line's library: the benchmark ([`bench`](mod@bench)), its scene set (the
//! procedural scenes and the shared meshes beside the repository) and its metrics (exact
//! ray-cast shadows), kept out of the `fiatlux` library so that a user of the renderer gets
//! none of the command line's dependencies.
#![warn(missing_docs)]

pub mod bench;
