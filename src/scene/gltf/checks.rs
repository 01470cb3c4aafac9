//! Every accessor checked against its buffer view and buffer before anything reads it: the element
//! count within the caps, each element (at its stride) inside the view, the view inside its buffer,
//! sparse indices and values likewise. The `gltf` crate's validation checks references, not byte
//! ranges; after this, its readers cannot run out of data.

use std::borrow::Cow;

use super::{GltfError, MAX_ACCESSOR_COUNT};

/// Whether `offset + stride * (count - 1) + element` bytes fit in `view` of `buffers`.
fn check_range(
    path: &str,
    view: &gltf::buffer::View,
    buffers: &[Cow<[u8]>],
    offset: usize,
    count: usize,
    element: usize,
    stride: usize,
) -> Result<(), GltfError> {
    let buffer = buffers.get(view.buffer().index()).ok_or_else(|| {
        GltfError::at(
            path,
            format!(
                "its view names buffer {}, which does not exist",
                view.buffer().index()
            ),
        )
    })?;
    let view_end = view.offset().checked_add(view.length());
    if view_end.is_none_or(|end| end > buffer.len()) {
        return Err(GltfError::at(
            format!("bufferViews[{}]", view.index()),
            format!(
                "bytes {}..{} run past the end of buffer {} ({} bytes)",
                view.offset(),
                view.offset().saturating_add(view.length()),
                view.buffer().index(),
                buffer.len()
            ),
        ));
    }
    let needed = count
        .checked_sub(1)
        .and_then(|n| n.checked_mul(stride))
        .and_then(|n| n.checked_add(element))
        .and_then(|n| n.checked_add(offset));
    match needed {
        Some(end) if end <= view.length() => Ok(()),
        _ => Err(GltfError::at(
            path,
            format!(
                "{count} elements of {element} bytes every {stride} bytes from byte {offset} run past \
                 the end of buffer view {} ({} bytes)",
                view.index(),
                view.length()
            ),
        )),
    }
}

/// Checks every accessor of the document against `buffers`.
pub(super) fn accessors(document: &gltf::Document, buffers: &[Cow<[u8]>]) -> Result<(), GltfError> {
    for accessor in document.accessors() {
        let path = format!("accessors[{}]", accessor.index());
        let count = accessor.count();
        if count == 0 {
            return Err(GltfError::at(
                path,
                "count is 0; an accessor holds at least one element",
            ));
        }
        if count > MAX_ACCESSOR_COUNT {
            return Err(GltfError::at(
                path,
                format!("count {count} is over toonbox's cap of {MAX_ACCESSOR_COUNT}"),
            ));
        }
        let element = accessor.size();
        if let Some(view) = accessor.view() {
            let stride = view.stride().unwrap_or(element);
            if stride < element {
                return Err(GltfError::at(
                    format!("bufferViews[{}].byteStride", view.index()),
                    format!("{stride} is less than the {element}-byte elements of {path}"),
                ));
            }
            check_range(
                &path,
                &view,
                buffers,
                accessor.offset(),
                count,
                element,
                stride,
            )?;
        }
        if let Some(sparse) = accessor.sparse() {
            let n = sparse.count();
            if n == 0 || n > count {
                return Err(GltfError::at(
                    format!("{path}.sparse.count"),
                    format!("{n} is not between 1 and the accessor's count {count}"),
                ));
            }
            let indices = sparse.indices();
            let size = indices.index_type().size();
            let view = indices.view();
            if view.stride().is_some() {
                return Err(GltfError::at(
                    format!("bufferViews[{}].byteStride", view.index()),
                    format!(
                        "the view holds {path}'s sparse indices, and a sparse index view has no \
                         byteStride (its indices are tightly packed)"
                    ),
                ));
            }
            check_range(
                &format!("{path}.sparse.indices"),
                &view,
                buffers,
                indices.offset(),
                n,
                size,
                size,
            )?;
            sparse_indices_in_range(&path, &view, buffers, indices.offset(), n, size, count)?;
            let values = sparse.values();
            check_range(
                &format!("{path}.sparse.values"),
                &values.view(),
                buffers,
                values.offset(),
                n,
                element,
                element,
            )?;
        }
    }
    Ok(())
}

/// Each of the `n` sparse indices (of `size` bytes, from byte `offset` of `view`) below `count`,
/// the accessor's element count: the `gltf` crate's reader would write past its output
/// otherwise. The range was checked by [`check_range`].
fn sparse_indices_in_range(
    path: &str,
    view: &gltf::buffer::View,
    buffers: &[Cow<[u8]>],
    offset: usize,
    n: usize,
    size: usize,
    count: usize,
) -> Result<(), GltfError> {
    let start = view.offset() + offset;
    let Some(bytes) =
        (buffers.get(view.buffer().index())).and_then(|b| b.get(start..start + n * size))
    else {
        return Err(GltfError::at(
            format!("{path}.sparse.indices"),
            "cannot be read",
        ));
    };
    for (k, index) in bytes.chunks_exact(size).enumerate() {
        let value = index
            .iter()
            .rev()
            .fold(0usize, |v, &b| (v << 8) | b as usize);
        if value >= count {
            return Err(GltfError::at(
                format!("{path}.sparse.indices"),
                format!("index {k} is {value}, past the accessor's {count} elements"),
            ));
        }
    }
    Ok(())
}
