//! Where a file's bytes are and whether they fit: URIs, buffers, bufferViews and accessors,
//! checked before anything is read.

use super::super::asset_path;
use ::gltf::accessor::{DataType, Dimensions};
use std::path::{Path, PathBuf};

/// Decodes `%XX` escapes of a relative URI (glTF URIs are percent-encoded); `None` when an
/// escape is malformed or the result is not UTF-8.
fn percent_decode(uri: &str) -> Option<String> {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = std::str::from_utf8(bytes.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

/// Where a relative URI points, found as MTL maps are; the second value is a warning when
/// the file used is not the one written.
pub(super) fn resolve_uri(
    dir: &Path,
    uri: &str,
) -> std::result::Result<(PathBuf, Option<String>), String> {
    let decoded = percent_decode(uri).ok_or_else(|| format!("URI `{uri}` is malformed"))?;
    if decoded.contains(':') && !decoded.starts_with("file:") {
        return Err(format!(
            "URI `{uri}` uses a scheme other than data: or a relative path"
        ));
    }
    let relative = decoded
        .strip_prefix("file://")
        .or_else(|| decoded.strip_prefix("file:"))
        .unwrap_or(&decoded);
    Ok(asset_path::find(dir, relative))
}

/// Every buffer's bytes: the binary chunk, a data URI or a file.
pub(super) fn read_buffers(
    document: &::gltf::Document,
    mut blob: Option<Vec<u8>>,
    dir: &Path,
    warnings: &mut Vec<String>,
) -> std::result::Result<Vec<Vec<u8>>, String> {
    let mut buffers = Vec::new();
    for buffer in document.buffers() {
        let i = buffer.index();
        let data = match buffer.source() {
            ::gltf::buffer::Source::Bin => blob
                .take()
                .ok_or_else(|| format!("buffer {i} refers to a binary chunk the file lacks"))?,
            ::gltf::buffer::Source::Uri(uri) if uri.starts_with("data:") => {
                ::gltf::buffer::Data::from_source(buffer.source(), None)
                    .map_err(|e| format!("buffer {i}: its data URI cannot be decoded: {e}"))?
                    .0
            }
            ::gltf::buffer::Source::Uri(uri) => {
                let (path, note) = resolve_uri(dir, uri).map_err(|e| format!("buffer {i}: {e}"))?;
                warnings.extend(note.map(|n| format!("buffer {i}: {n}")));
                std::fs::read(&path)
                    .map_err(|e| format!("buffer {i}: cannot read {}: {e}", path.display()))?
            }
        };
        if data.len() < buffer.length() {
            return Err(format!(
                "buffer {i} has {} bytes but declares {}: the file is truncated",
                data.len(),
                buffer.length()
            ));
        }
        buffers.push(data);
    }
    Ok(buffers)
}

/// Every bufferView lies inside its buffer.
pub(super) fn check_views(
    document: &::gltf::Document,
    buffers: &[Vec<u8>],
) -> std::result::Result<(), String> {
    for view in document.views() {
        let len = buffers[view.buffer().index()].len() as u128;
        let end = view.offset() as u128 + view.length() as u128;
        if end > len {
            return Err(format!(
                "bufferView {} (bytes {}..{end}) lies outside buffer {} ({len} bytes)",
                view.index(),
                view.offset(),
                view.buffer().index()
            ));
        }
    }
    Ok(())
}

/// Checks that accessor `a` can be read as `what` (its allowed types) without reading out of
/// bounds: its elements lie inside its bufferView, and so do a sparse part's.
pub(super) fn check_accessor(
    a: &::gltf::Accessor,
    what: &str,
    dimensions: Dimensions,
    types: &[DataType],
) -> std::result::Result<(), String> {
    let i = a.index();
    if a.dimensions() != dimensions || !types.contains(&a.data_type()) {
        return Err(format!(
            "accessor {i} ({what}) is {:?} of {:?}; the specification requires {dimensions:?} of {types:?}",
            a.dimensions(),
            a.data_type()
        ));
    }
    if a.count() == 0 {
        return Err(format!("accessor {i} ({what}) has no elements"));
    }
    // In u128: a count or stride from the file must not overflow the arithmetic.
    let element = a.size() as u64;
    let fits = |offset: usize, stride: u64, count: u64, view: &::gltf::buffer::View| {
        offset as u128 + stride as u128 * (count as u128 - 1) + element as u128
            <= view.length() as u128
    };
    match a.view() {
        Some(view) => {
            let stride = view.stride().map_or(element, |s| s as u64);
            if stride < element || !fits(a.offset(), stride, a.count() as u64, &view) {
                return Err(format!(
                    "accessor {i} ({what}): {} elements of {element} bytes (stride {stride}) from byte {} do not fit bufferView {} ({} bytes)",
                    a.count(),
                    a.offset(),
                    view.index(),
                    view.length()
                ));
            }
        }
        None if a.sparse().is_none() => {
            return Err(format!(
                "accessor {i} ({what}) has neither a bufferView nor sparse data"
            ))
        }
        None => {}
    }
    if let Some(sparse) = a.sparse() {
        let n = sparse.count() as u64;
        let indices = sparse.indices();
        let values = sparse.values();
        let index_size = match indices.index_type() {
            ::gltf::accessor::sparse::IndexType::U8 => 1,
            ::gltf::accessor::sparse::IndexType::U16 => 2,
            ::gltf::accessor::sparse::IndexType::U32 => 4,
        };
        let fits_view = |offset: usize, size: u64, view: ::gltf::buffer::View| {
            offset as u128 + n as u128 * size as u128 <= view.length() as u128
        };
        let ok = n >= 1
            && n <= a.count() as u64
            && fits_view(indices.offset(), index_size, indices.view())
            && fits_view(values.offset(), element, values.view());
        if !ok {
            return Err(format!(
                "accessor {i} ({what}): its sparse part does not fit its bufferViews"
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percent_escapes_decode_and_bad_ones_are_refused() {
        assert_eq!(percent_decode("a%20b.bin").unwrap(), "a b.bin");
        assert!(percent_decode("a%2").is_none());
        assert!(percent_decode("a%zz").is_none());
        assert!(percent_decode("%ff").is_none()); // not UTF-8
    }
}
