//! The scene's shadow maps: one depth texture array whose layers hold square tiles (`pack`), the
//! slices each shadowed light needs fitted to what its frustum sees (`shadow_fit`), and the uniform
//! the scene shader reads. Built with the `GpuScene` (they depend on the lights and the objects
//! only) and filled by `ShadowPass`.

use bytemuck::Zeroable;
use glam::Mat4;

use super::context::Gpu;
use super::cull::Frustum;
use super::shadow_fit::{self, Bounds};
use super::uniforms::{MAX_DIRECTIONAL, MAX_POINT, MAX_SHADOW_SLICES, MAX_SPOT, ShadowsUniform};
use crate::diagnostic::{Diagnostic, Severity};
use crate::scene::{Lights, ShadowMap};

pub const SHADOW_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// Slices' view-projections live in one buffer at this stride (bound at a per-slice offset).
pub(crate) const SLICE_STRIDE: u64 = 256;

/// One map to draw: a square tile of a layer of the array (maps smaller than the array's side
/// share a layer, so a point light's six 1024² faces take two 2048² layers, not six), and the
/// casters its frustum holds.
pub struct Slice {
    pub view_proj: Mat4,
    pub resolution: u32,
    pub layer: u32,
    /// The tile's top-left texel in its layer.
    pub origin: (u32, u32),
    /// Indices into `GpuScene::objects`.
    pub casters: Vec<usize>,
}

/// Where a tile sits: its layer and its top-left texel.
type Tile = (u32, (u32, u32));

/// Places square tiles of the given sides (each at most `side`) in layers of `side`²: (layer,
/// origin) per tile, in input order, and the number of layers. Largest first, in shelves: a row of
/// tiles as tall as its first, the next row below it, the next layer when a row would not fit. A
/// 1024² spot map and a point light's six 512² faces share one 2048² layer (the default scene:
/// two layers beside the sun's, not three).
fn pack(resolutions: &[u32], side: u32) -> (Vec<Tile>, u32) {
    let mut order: Vec<usize> = (0..resolutions.len()).collect();
    order.sort_by_key(|&i| std::cmp::Reverse(resolutions[i]));
    let mut placed = vec![(0, (0, 0)); resolutions.len()];
    // The current layer, the top of its current shelf, that shelf's height, and the next free x.
    let (mut layer, mut shelf_y, mut shelf_h, mut x) = (0u32, 0u32, 0u32, 0u32);
    for (n, i) in order.into_iter().enumerate() {
        let res = resolutions[i].clamp(1, side);
        if n > 0 && x + res > side {
            // A new shelf below, or a new layer when it would not fit.
            (shelf_y, x) = (shelf_y + shelf_h, 0);
            if shelf_y + res > side {
                (layer, shelf_y) = (layer + 1, 0);
            }
            shelf_h = 0;
        }
        shelf_h = shelf_h.max(res);
        placed[i] = (layer, (x, shelf_y));
        x += res;
    }
    let layers = if resolutions.is_empty() { 0 } else { layer + 1 };
    (placed, layers)
}

pub struct ShadowMaps {
    pub slices: Vec<Slice>,
    /// Every slice, for the scene pass's sampling (`texture_depth_2d_array`).
    pub array_view: wgpu::TextureView,
    /// One view per layer, for drawing.
    pub(crate) layer_views: Vec<wgpu::TextureView>,
    pub uniform: ShadowsUniform,
    /// A nearest comparison (the PCF filter averages 3×3 of its lookups).
    pub sampler: wgpu::Sampler,
    /// The array's side in texels (the largest resolution asked for, within the device's limit).
    pub side: u32,
    /// Where each point and spot light with a map gives light.
    reaches: Vec<Reach>,
}

/// A light type's index in `ShadowsUniform`'s per-type bit masks.
const DIRECTIONAL: usize = 0;
const POINT: usize = 1;
const SPOT: usize = 2;

/// Where a point or spot light can give light: a sphere, and for a spot its cone (axis,
/// half-angle in degrees). What lies wholly outside receives nothing from the light, shadowed or
/// not, and cannot shadow anything it lights.
#[derive(Debug, Clone, Copy)]
pub struct Reach {
    kind: usize,
    position: glam::Vec3,
    range: f32,
    cone: Option<(glam::Vec3, f32)>,
}

impl Reach {
    fn holds(&self, bounds: Bounds, with_cone: bool) -> bool {
        let cone = self.cone.filter(|_| with_cone);
        shadow_fit::reaches(self.position, self.range, cone, bounds)
    }
}

/// The slices a light asks for, before they are placed in the array.
struct Wanted {
    view_proj: Mat4,
    map: ShadowMap,
    /// The casters it may draw (those within the light's reach), by object index.
    casters: Vec<(usize, Bounds)>,
}

/// Fits the slices of every shadowed light, fills the uniform's per-light fields (enabled and PCF
/// bits, first slice) and returns the slices, the reach of each light that got one, and how many
/// lights found no room among the `MAX_SHADOW_SLICES`.
fn fit(
    lights: &Lights,
    casters: &[(usize, Bounds)],
    links: &[crate::scene::linking::Links],
    floor: f32,
    uniform: &mut ShadowsUniform,
) -> (Vec<Wanted>, Vec<Reach>, usize) {
    let (mut wanted, mut reaches, mut dropped) = (Vec::new(), Vec::new(), 0);
    let range = |a: &crate::scene::Attenuation| shadow_fit::reach(a.kc, a.kl, a.kq, floor);
    let mut add = |kind: usize, i: usize, map: ShadowMap, reach: Option<Reach>| {
        // A point or spot light's maps hold only the casters within its reach (its fit too),
        // and every light's only the objects it lights (linking).
        let near: Vec<(usize, Bounds)> = (casters.iter())
            .filter(|(o, _)| links.get(*o).is_none_or(|l| l.lights(kind, i)))
            .filter(|(_, b)| reach.is_none_or(|r| r.holds(*b, false)))
            .copied()
            .collect();
        let bounds: Vec<Bounds> = near.iter().map(|(_, b)| *b).collect();
        let l = lights;
        let maps: Vec<Mat4> = match kind {
            DIRECTIONAL => {
                let d = &l.directional[i];
                shadow_fit::directional(d.direction, &bounds, map.resolution)
                    .into_iter()
                    .collect()
            }
            POINT => shadow_fit::point(l.point[i].position, &bounds).map_or(vec![], Vec::from),
            _ => {
                let s = &l.spot[i];
                shadow_fit::spot(s.position, s.direction, s.cone_deg, &bounds)
                    .into_iter()
                    .collect()
            }
        };
        if maps.is_empty() {
            return;
        }
        if wanted.len() + maps.len() > MAX_SHADOW_SLICES {
            dropped += 1;
            return;
        }
        let first = wanted.len() as u32;
        let firsts = match kind {
            DIRECTIONAL => uniform.directional.as_flattened_mut(),
            POINT => uniform.point.as_flattened_mut(),
            _ => uniform.spot.as_flattened_mut(),
        };
        firsts[i] = first;
        uniform.enabled[kind] |= 1 << i;
        uniform.pcf[kind] |= (map.pcf as u32) << i;
        reaches.extend(reach);
        wanted.extend(maps.into_iter().map(|view_proj| Wanted {
            view_proj,
            map,
            casters: near.clone(),
        }));
    };
    for (i, d) in lights.directional.iter().enumerate().take(MAX_DIRECTIONAL) {
        if d.shadows {
            add(DIRECTIONAL, i, d.shadow_map, None);
        }
    }
    for (i, s) in lights.spot.iter().enumerate().take(MAX_SPOT) {
        if s.shadows {
            let reach = Reach {
                kind: SPOT,
                position: s.position,
                range: range(&s.attenuation),
                cone: Some((s.direction, s.cone_deg)),
            };
            add(SPOT, i, s.shadow_map, Some(reach));
        }
    }
    for (i, p) in lights.point.iter().enumerate().take(MAX_POINT) {
        if p.shadows {
            let reach = Reach {
                kind: POINT,
                position: p.position,
                range: range(&p.attenuation),
                cone: None,
            };
            add(POINT, i, p.shadow_map, Some(reach));
        }
    }
    (wanted, reaches, dropped)
}

impl ShadowMaps {
    /// Fits a slice to each shadowed light (`objects`: each object's world bounds, and whether it
    /// casts: drawn at all and asked to) and makes the array; lights beyond `MAX_SHADOW_SLICES` or
    /// with nothing to shadow get none. Warnings say what was dropped or shrunk. `floor`: the
    /// smallest attenuation the attenuation ramp lights (see `shadow_fit::reach`).
    pub fn new(
        gpu: &Gpu,
        lights: &Lights,
        objects: &[(Bounds, bool, crate::scene::linking::Links)],
        floor: f32,
        warnings: &mut Vec<Diagnostic>,
    ) -> ShadowMaps {
        let casters: Vec<(usize, Bounds)> = (objects.iter().enumerate())
            .filter(|(_, (_, casts, _))| *casts)
            .map(|(i, (b, _, _))| (i, *b))
            .collect();
        let links: Vec<_> = objects.iter().map(|(_, _, l)| *l).collect();
        let mut uniform = ShadowsUniform::zeroed();
        uniform.reach[0] = floor;
        let (wanted, reaches, dropped) = fit(lights, &casters, &links, floor, &mut uniform);
        if dropped > 0 {
            warnings.push(Diagnostic::file(
                "scene",
                Severity::Warning,
                format!(
                    "{dropped} shadowed light(s) beyond the {MAX_SHADOW_SLICES} shadow slices \
                     cast no shadow (a point light takes six slices, the others one)"
                ),
                vec![],
            ));
        }
        let limits = gpu.device.limits();
        let asked = wanted.iter().map(|w| w.map.resolution).max().unwrap_or(1);
        let side = asked.min(limits.max_texture_dimension_2d).max(1);
        if asked > side {
            warnings.push(Diagnostic::file(
                "scene",
                Severity::Warning,
                format!("a {asked}² shadow map is over this GPU's texture limit; made {side}²"),
                vec![],
            ));
        }
        let resolutions: Vec<u32> = wanted.iter().map(|w| w.map.resolution.min(side)).collect();
        let (tiles, used_layers) = pack(&resolutions, side);
        let layers = array_layers(used_layers).min(limits.max_texture_array_layers);
        let texture = gpu.create_texture(&wgpu::TextureDescriptor {
            label: Some("ShadowMaps::array"),
            size: wgpu::Extent3d {
                width: side,
                height: side,
                depth_or_array_layers: layers,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: SHADOW_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let array_view = texture.create_view(&wgpu::TextureViewDescriptor {
            label: Some("ShadowMaps::array_view"),
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            ..Default::default()
        });
        let layer_views = (0..used_layers)
            .map(|layer| {
                texture.create_view(&wgpu::TextureViewDescriptor {
                    label: Some("ShadowMaps::layer"),
                    dimension: Some(wgpu::TextureViewDimension::D2),
                    base_array_layer: layer,
                    array_layer_count: Some(1),
                    ..Default::default()
                })
            })
            .collect();
        let slices: Vec<Slice> = (wanted.iter().zip(&tiles))
            .map(|(w, (layer, origin))| {
                let frustum = Frustum::from_view_proj(w.view_proj);
                Slice {
                    view_proj: w.view_proj,
                    resolution: w.map.resolution.min(side),
                    layer: *layer,
                    origin: *origin,
                    casters: (w.casters.iter())
                        .filter(|(_, (min, max))| frustum.intersects_aabb(*min, *max))
                        .map(|(i, _)| *i)
                        .collect(),
                }
            })
            .collect();
        let texel = 1.0 / side as f32;
        for ((gpu_slice, slice), w) in uniform.slices.iter_mut().zip(&slices).zip(&wanted) {
            gpu_slice.view_proj = slice.view_proj.to_cols_array_2d();
            gpu_slice.params = [
                slice.resolution as f32 * texel,
                w.map.bias,
                side as f32,
                slice.layer as f32,
            ];
            gpu_slice.tile = [
                slice.origin.0 as f32 * texel,
                slice.origin.1 as f32 * texel,
                0.0,
                0.0,
            ];
        }
        let sampler = gpu.device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("ShadowMaps::sampler"),
            compare: Some(wgpu::CompareFunction::LessEqual),
            ..Default::default()
        });
        ShadowMaps {
            slices,
            array_view,
            layer_views,
            uniform,
            sampler,
            side,
            reaches,
        }
    }

    /// Whether any light has a map to draw.
    pub fn any(&self) -> bool {
        !self.slices.is_empty()
    }

    /// Whether a point light / a spot light with a shadow map reaches a box (by range, and a
    /// spot's cone): where neither does, the scene pass can leave their lookups out.
    pub fn reached_by(&self, bounds: Bounds) -> (bool, bool) {
        let by = |kind| (self.reaches.iter()).any(|r| r.kind == kind && r.holds(bounds, true));
        (by(POINT), by(SPOT))
    }
}

/// The array's layer count for `slices` used layers. wgpu's GL backend guesses a texture's view dimension
/// from its layer count (1: D2, 6 or a multiple of 6: Cube or CubeArray), so the array never has
/// those counts: a spare layer keeps it a D2 array there.
fn array_layers(used: u32) -> u32 {
    let layers = used.max(2);
    if layers.is_multiple_of(6) {
        layers + 1
    } else {
        layers
    }
}

#[cfg(test)]
mod tests {
    use super::{Tile, pack};

    /// No two tiles of a layer overlap, and each stays inside its 2048² layer.
    fn assert_no_overlap(tiles: &[Tile], res: &[u32]) {
        for (i, a) in tiles.iter().enumerate() {
            assert!(
                a.1.0 + res[i] <= 2048 && a.1.1 + res[i] <= 2048,
                "tile {i} leaves its layer"
            );
            for (j, b) in tiles.iter().enumerate().skip(i + 1) {
                let overlap = a.0 == b.0
                    && a.1.0 < b.1.0 + res[j]
                    && b.1.0 < a.1.0 + res[i]
                    && a.1.1 < b.1.1 + res[j]
                    && b.1.1 < a.1.1 + res[i];
                assert!(!overlap, "tiles {i} and {j} overlap");
            }
        }
    }

    #[test]
    fn smaller_maps_share_a_layer_and_never_overlap() {
        // A 2048 sun, a 2048 spot, six 1024 faces: four layers, the faces four to a layer.
        let res = [2048, 2048, 1024, 1024, 1024, 1024, 1024, 1024];
        let (tiles, layers) = pack(&res, 2048);
        assert_eq!(layers, 4);
        assert_eq!(&tiles[..2], &[(0, (0, 0)), (1, (0, 0))]);
        assert_eq!(tiles[2..6].iter().filter(|t| t.0 == 2).count(), 4);
        assert_eq!(tiles[6].0, 3);
        assert_no_overlap(&tiles, &res);
        assert_eq!(pack(&[], 2048).1, 0);
    }

    #[test]
    fn tiles_of_different_sizes_share_a_layer() {
        // The default scene: the sun at 2048², a spot at 1024², a point light's six 512² faces.
        let res = [2048, 1024, 512, 512, 512, 512, 512, 512];
        let (tiles, layers) = pack(&res, 2048);
        assert_eq!(layers, 2);
        assert_eq!(tiles[0], (0, (0, 0)));
        assert!(tiles[1..].iter().all(|t| t.0 == 1));
        assert_no_overlap(&tiles, &res);
    }
}
