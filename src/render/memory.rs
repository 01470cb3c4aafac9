//! GPU memory by kind: the bytes of every texture and buffer the renderer holds now, summed from
//! what each part keeps (a view counts its texture). Each owner adds its own (`memory` methods
//! on the targets, the scene, the passes), so the table is what is alive at the moment it is
//! made, not what was ever created: wgpu frees an object when its last handle (views and bind
//! groups included) goes, and tells no one, so a counter in `Gpu` could only add. Printed by
//! `toonbox bench` and `toonbox info --memory`; its total is in the editor's frame panel.

use std::collections::BTreeMap;
use std::fmt::Write;

/// What a texture or buffer is for, as the memory table groups them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum MemoryKind {
    /// The frame's colour, normal, id and depth targets.
    Targets,
    ShadowMaps,
    Sky,
    /// Vertex and index buffers (and the hull's smooth normals, the tints).
    Meshes,
    /// Albedo and normal maps, the ramp atlas, the per-object table.
    Textures,
    /// The post chain's outputs and parameter buffers.
    Post,
    /// The jump flood's fields.
    Flood,
    /// The pixel inspector's targets and buffers.
    Probe,
    /// Uniforms, overlays and everything else small.
    Other,
}

impl MemoryKind {
    pub fn name(self) -> &'static str {
        match self {
            MemoryKind::Targets => "frame targets",
            MemoryKind::ShadowMaps => "shadow maps",
            MemoryKind::Sky => "sky",
            MemoryKind::Meshes => "meshes",
            MemoryKind::Textures => "textures",
            MemoryKind::Post => "post chain",
            MemoryKind::Flood => "flood fields",
            MemoryKind::Probe => "inspector",
            MemoryKind::Other => "uniforms and other",
        }
    }
}

/// Bytes held, by kind.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct MemoryUse {
    bytes: BTreeMap<MemoryKind, u64>,
}

impl MemoryUse {
    pub fn add(&mut self, kind: MemoryKind, bytes: u64) {
        *self.bytes.entry(kind).or_default() += bytes;
    }

    pub fn texture(&mut self, kind: MemoryKind, texture: &wgpu::Texture) {
        self.add(kind, texture_bytes(texture));
    }

    /// The texture a view shows (count each texture once: one view of it, or the texture).
    pub fn view(&mut self, kind: MemoryKind, view: &wgpu::TextureView) {
        self.texture(kind, view.texture());
    }

    pub fn buffer(&mut self, kind: MemoryKind, buffer: &wgpu::Buffer) {
        self.add(kind, buffer.size());
    }

    pub fn of(&self, kind: MemoryKind) -> u64 {
        self.bytes.get(&kind).copied().unwrap_or(0)
    }

    pub fn total(&self) -> u64 {
        self.bytes.values().sum()
    }

    /// A Markdown table: each kind's MB, largest first, and the total.
    pub fn table(&self) -> String {
        let mut rows: Vec<(MemoryKind, u64)> = self.bytes.iter().map(|(k, b)| (*k, *b)).collect();
        rows.sort_by_key(|(kind, bytes)| (std::cmp::Reverse(*bytes), *kind));
        let mut out = String::from("| GPU memory | MB |\n|---|---:|\n");
        for (kind, bytes) in rows {
            let _ = writeln!(out, "| {} | {:.1} |", kind.name(), mb(bytes));
        }
        let _ = writeln!(out, "| total | {:.1} |", mb(self.total()));
        out
    }
}

pub fn mb(bytes: u64) -> f64 {
    bytes as f64 / (1024.0 * 1024.0)
}

/// A texture's bytes: every mip level of every layer at its format's texel size.
pub fn texture_bytes(texture: &wgpu::Texture) -> u64 {
    let format = texture.format();
    // Depth formats without a fixed copy size (Depth24Plus) take four bytes a texel.
    let texel = format
        .block_copy_size(None)
        .or_else(|| format.block_copy_size(Some(wgpu::TextureAspect::DepthOnly)))
        .unwrap_or(4) as u64;
    let layers = texture.depth_or_array_layers() as u64;
    (0..texture.mip_level_count())
        .map(|level| {
            let side = |s: u32| (s >> level).max(1) as u64;
            side(texture.width()) * side(texture.height()) * layers * texel
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_lists_kinds_largest_first_with_a_total() {
        let mut m = MemoryUse::default();
        m.add(MemoryKind::Sky, 3 << 20);
        m.add(MemoryKind::ShadowMaps, 32 << 20);
        m.add(MemoryKind::Sky, 1 << 20);
        assert_eq!(m.of(MemoryKind::Sky), 4 << 20);
        assert_eq!(m.total(), 36 << 20);
        let table = m.table();
        let shadows = table.find("shadow maps").unwrap();
        assert!(shadows < table.find("sky").unwrap(), "{table}");
        assert!(table.contains("| total | 36.0 |"), "{table}");
    }
}
