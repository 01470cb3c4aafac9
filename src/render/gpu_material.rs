//! The scene's materials on the GPU: each one's uniform (colours, coefficients, ramp rows and
//! axes, rim, outline, hatching, MatCap, light tint: `MaterialUniform`, mirroring `Material` in
//! `shaders/common/scene.wgsl`) and its bind group with its albedo, normal, MatCap and mask maps, textures
//! uploaded once each and fitted to the device's limit.

use std::collections::BTreeMap;

use super::context::Gpu;
use super::gpu_util::{buffer, upload_image};
use super::scene_layouts::SceneLayouts;
use super::uniforms::{MaterialUniform, NO_RAMP};
use crate::diagnostic::{Diagnostic, Severity};
use crate::scene::assets::{Image, SceneAssets};
use crate::scene::{Albedo, HatchSpace, MatcapBlend, OutlineSpace, RimMask, Scene, srgb_to_linear};

pub struct GpuMaterial {
    pub bind_group: wgpu::BindGroup,
    /// The material feathers its band edges / has a rim light (its pipeline variant keeps them).
    pub feather: bool,
    pub rim: bool,
    /// The material hatches (its pipeline variant keeps the hatching).
    pub hatching: bool,
    /// The material has a MatCap (its pipeline variant keeps the lookup).
    pub matcap: bool,
    /// The material has a face shadow (its pipeline variant keeps the map's lookup).
    pub face_shadow: bool,
    /// The material has an inverted-hull outline (the hull pass draws its objects).
    pub outline: bool,
    /// The material asks for normal mapping and has a normal map.
    pub normal_mapping: bool,
}

impl GpuMaterial {
    /// Every material of `scene`, each one's index by name, and the textures they bind. `ramp_row`: the atlas row a ramp
    /// name starts at.
    pub fn build_all<'a>(
        gpu: &Gpu,
        layouts: &SceneLayouts,
        scene: &'a Scene,
        assets: &SceneAssets,
        ramp_row: &dyn Fn(&str) -> u32,
        warnings: &mut Vec<Diagnostic>,
    ) -> (
        Vec<GpuMaterial>,
        BTreeMap<&'a str, usize>,
        Vec<wgpu::TextureView>,
    ) {
        let max_side = gpu.device.limits().max_texture_dimension_2d;
        let white = upload_image(
            gpu,
            "GpuScene::white",
            &Image::solid([255; 4]),
            wgpu::TextureFormat::Rgba8UnormSrgb,
            false,
        );
        let flat = upload_image(
            gpu,
            "GpuScene::flat_normal",
            &Image::solid([128, 128, 255, 255]),
            wgpu::TextureFormat::Rgba8Unorm,
            false,
        );
        // One texture per decoded image and colour space: paths naming the same content share
        // one `Arc<Image>` (`scene::decoded`), so they share the upload too.
        let checker = std::sync::Arc::new(Image::checker());
        let mut views: BTreeMap<(*const Image, bool), wgpu::TextureView> = BTreeMap::new();
        let mut view_of = |path: &str, srgb: bool| -> wgpu::TextureView {
            let image = assets.images.get(path).unwrap_or(&checker);
            let key = (std::sync::Arc::as_ptr(image), srgb);
            if let Some(v) = views.get(&key) {
                return v.clone();
            }
            let fitted = image.fit_within(max_side);
            if let Some(smaller) = &fitted {
                warnings.push(over_limit(path, image, smaller, max_side));
            }
            let image = fitted.as_ref().unwrap_or(image);
            let format = if srgb {
                wgpu::TextureFormat::Rgba8UnormSrgb
            } else {
                wgpu::TextureFormat::Rgba8Unorm
            };
            let v = upload_image(gpu, "GpuScene::texture", image, format, true);
            views.insert(key, v.clone());
            v
        };

        let mut material_index = BTreeMap::new();
        let mut materials = Vec::new();
        for (name, m) in &scene.materials {
            material_index.insert(name.as_str(), materials.len());
            let (color, albedo_view) = match &m.albedo {
                Albedo::Color(c) => (srgb_to_linear(*c), white.clone()),
                Albedo::Texture(p) => ([1.0; 3], view_of(p, true)),
            };
            let normal_view = m
                .normal_map
                .as_deref()
                .map_or(flat.clone(), |p| view_of(p, false));
            let matcap = m.matcap.as_ref();
            let matcap_view = matcap.map_or(white.clone(), |c| view_of(&c.texture, true));
            let mask_view = (matcap.and_then(|c| c.mask.as_deref()))
                .map_or(white.clone(), |p| view_of(p, false));
            let face = m.face_shadow.as_ref();
            let face_view = face.map_or(white.clone(), |f| view_of(&f.map, false));
            let rim = m.rim.as_ref();
            let outline = m.outline.as_ref();
            // Each ramp's rows and second axis: [rows, axis kind (0 none), near, far].
            let axis = |name: Option<&str>| {
                let Some(name) = name else {
                    return [1.0, 0.0, 0.0, 1.0];
                };
                let rows = assets.ramp_row_count(name) as f32;
                let kind = scene
                    .ramps
                    .get(name)
                    .and_then(|r| r.axis)
                    .map_or([0.0, 0.0, 1.0], |a| a.gpu());
                [rows, kind[0], kind[1], kind[2]]
            };
            let axes = [
                axis(Some(&m.ramp)),
                axis(m.specular_ramp.as_deref()),
                axis(rim.and_then(|r| r.ramp.as_deref())),
            ];
            let uniform = MaterialUniform {
                axes,
                albedo: [
                    color[0],
                    color[1],
                    color[2],
                    matches!(m.albedo, Albedo::Texture(_)) as u32 as f32,
                ],
                coeffs: [m.ka, m.kd, m.ks, m.shininess.max(0.0)],
                ramps: [
                    ramp_row(&m.ramp),
                    m.specular_ramp.as_deref().map_or(NO_RAMP, ramp_row),
                    rim.and_then(|r| r.ramp.as_deref())
                        .map_or(NO_RAMP, ramp_row),
                    0,
                ],
                shading: [
                    m.shading_shift,
                    m.specular_shift,
                    m.feather,
                    rim.is_some() as u32 as f32,
                ],
                rim: rim.map_or([0.0; 4], |r| {
                    let c = srgb_to_linear(r.color);
                    [c[0], c[1], c[2], r.power]
                }),
                rim_shape: rim.map_or([0.0; 4], |r| {
                    let mask = match r.mask {
                        RimMask::None => 0.0,
                        RimMask::Light => 1.0,
                        RimMask::Up => 2.0,
                    };
                    [r.width, mask, 0.0, 0.0]
                }),
                outline: outline.map_or([0.0; 4], |o| {
                    let c = srgb_to_linear(o.color);
                    [c[0], c[1], c[2], o.width]
                }),
                outline_shape: outline.map_or([0.0; 4], |o| {
                    let space = (o.space == OutlineSpace::World) as u32 as f32;
                    [space, o.near, o.far, o.min_scale]
                }),
                hatching: m.hatching.as_ref().map_or([0.0; 4], |h| {
                    let tones = h.tones.clamp(2, 4) as f32;
                    [tones, h.spacing.max(1e-3), h.width, h.ink]
                }),
                hatch_space: m.hatching.as_ref().map_or([0.0; 4], |h| {
                    [(h.space == HatchSpace::Object) as u32 as f32, 0.0, 0.0, 0.0]
                }),
                matcap: matcap.map_or([0.0; 4], |c| {
                    let tint = srgb_to_linear(c.color);
                    [tint[0], tint[1], tint[2], c.strength]
                }),
                matcap_blend: matcap.map_or([0.0; 4], |c| {
                    let blend = match c.blend {
                        MatcapBlend::Add => 1.0,
                        MatcapBlend::Multiply => 2.0,
                        MatcapBlend::Mix => 3.0,
                    };
                    [blend, 0.0, 0.0, 0.0]
                }),
                face_forward: face.map_or([0.0; 4], |f| {
                    let v = f.forward.normalize_or_zero();
                    [v.x, v.y, v.z, 1.0]
                }),
                face_right: face.map_or([0.0; 4], |f| {
                    let v = f.right.normalize_or_zero();
                    [v.x, v.y, v.z, f.feather]
                }),
                light_tint: {
                    let t = m.light_color;
                    [t.base, t.shade, t.highlight, t.rim].map(|on| on as u32 as f32)
                },
                outline_channel: outline.map_or([0.0; 4], |o| {
                    let mut mask = [0.0; 4];
                    if let Some(i) = o.width_channel.index() {
                        mask[i] = 1.0;
                    }
                    mask
                }),
            };
            let ubuf = buffer(
                gpu,
                "GpuMaterial::uniform",
                bytemuck::bytes_of(&uniform),
                wgpu::BufferUsages::UNIFORM,
            );
            let bind_group = gpu.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("GpuMaterial::bind_group"),
                layout: &layouts.material,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: ubuf.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: wgpu::BindingResource::TextureView(&albedo_view),
                    },
                    wgpu::BindGroupEntry {
                        binding: 2,
                        resource: wgpu::BindingResource::TextureView(&normal_view),
                    },
                    wgpu::BindGroupEntry {
                        binding: 3,
                        resource: wgpu::BindingResource::TextureView(&matcap_view),
                    },
                    wgpu::BindGroupEntry {
                        binding: 4,
                        resource: wgpu::BindingResource::TextureView(&mask_view),
                    },
                    wgpu::BindGroupEntry {
                        binding: 5,
                        resource: wgpu::BindingResource::TextureView(&face_view),
                    },
                ],
            });
            materials.push(GpuMaterial {
                bind_group,
                feather: m.feather > 0.0,
                rim: m.rim.is_some(),
                outline: m.outline.as_ref().is_some_and(|o| o.width > 0.0),
                hatching: m.hatching.is_some(),
                matcap: m.matcap.is_some(),
                face_shadow: m.face_shadow.is_some(),
                normal_mapping: m.normal_mapping && m.normal_map.is_some(),
            });
        }
        // Every texture made, once each (what the memory table counts).
        let textures = [white, flat]
            .into_iter()
            .chain(views.into_values())
            .collect();
        (materials, material_index, textures)
    }
}

/// The warning for a texture downscaled to fit the device.
pub fn over_limit(path: &str, image: &Image, smaller: &Image, max_side: u32) -> Diagnostic {
    Diagnostic::file(
        path,
        Severity::Warning,
        format!(
            "{}×{} is over this GPU's texture limit ({max_side}); downscaled to {}×{}",
            image.width, image.height, smaller.width, smaller.height
        ),
        vec![],
    )
}
