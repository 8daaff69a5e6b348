//! Buffer data of a glTF document: the GLB blob, `data:` URIs, or files beside the document.
//!
//! `gltf::import` would also decode every image (and fail on a missing texture that we never
//! use), so buffers are resolved here; images are ignored.

use std::path::Path;

use base64::Engine as _;
use percent_encoding::percent_decode_str;

use super::LoadError;

/// Loads every buffer of `doc`, checking that each holds at least its declared `byteLength`.
pub(crate) fn load_buffers(
    doc: &gltf::Document,
    blob: Option<Vec<u8>>,
    base_dir: Option<&Path>,
    file: &str,
) -> Result<Vec<Vec<u8>>, LoadError> {
    let mut blob = blob;
    let mut out = Vec::new();
    for buffer in doc.buffers() {
        let index = buffer.index();
        let data = match buffer.source() {
            gltf::buffer::Source::Bin => blob.take().ok_or_else(|| LoadError::Buffer {
                file: file.to_string(),
                index,
                problem: "refers to the GLB binary chunk, which is missing".into(),
            })?,
            gltf::buffer::Source::Uri(uri) => {
                load_uri(uri, base_dir).map_err(|problem| LoadError::Buffer {
                    file: file.to_string(),
                    index,
                    problem,
                })?
            }
        };
        if data.len() < buffer.length() {
            return Err(LoadError::Buffer {
                file: file.to_string(),
                index,
                problem: format!(
                    "is truncated: {} bytes of the {} declared",
                    data.len(),
                    buffer.length()
                ),
            });
        }
        out.push(data);
    }
    Ok(out)
}

fn load_uri(uri: &str, base_dir: Option<&Path>) -> Result<Vec<u8>, String> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let (meta, payload) = rest
            .split_once(',')
            .ok_or_else(|| "has a malformed data URI (no ',')".to_string())?;
        if !meta.ends_with(";base64") {
            return Err("has a data URI that is not base64".into());
        }
        return base64::engine::general_purpose::STANDARD
            .decode(payload)
            .map_err(|e| format!("has a data URI that does not decode: {e}"));
    }
    if uri.contains("://") {
        return Err(format!("refers to '{uri}', which is not a local file"));
    }
    let decoded = percent_decode_str(uri)
        .decode_utf8()
        .map_err(|_| format!("has a URI that is not UTF-8: '{uri}'"))?;
    let path = match base_dir {
        Some(d) => d.join(decoded.as_ref()),
        None => Path::new(decoded.as_ref()).to_path_buf(),
    };
    std::fs::read(&path).map_err(|e| format!("file '{}' cannot be read: {e}", path.display()))
}
