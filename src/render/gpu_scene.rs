//! The scene on the GPU: mesh buffers, material bind groups (albedo, normal map, parameters),
//! the per-object uniform buffer, the ramp atlas, and the frame and light uniforms.
//! Built once per scene load from `SceneAssets`; per frame only the frame uniform changes.

use std::collections::{BTreeMap, BTreeSet};

use glam::{Mat4, Vec3};

use super::context::Gpu;
use super::gpu_material::GpuMaterial;
use super::gpu_mesh::GpuMesh;
use super::gpu_util::{buffer, upload_image};
use super::memory::{MemoryKind, MemoryUse};
use super::scene_layouts::SceneLayouts;
use super::shadow_maps::ShadowMaps;
use super::uniforms::{
    FrameUniforms, HairObject, LightsUniform, NO_RAMP, OBJECT_STRIDE, ObjectUniform,
};
use super::variant::Variant;
use crate::diagnostic::{Diagnostic, Severity};
use crate::scene::assets::{Image, SceneAssets};
use crate::scene::linking::Links;
use crate::scene::ramp::RAMP_WIDTH;
use crate::scene::{RampAxis, Scene, srgb_to_linear};

pub struct GpuObject {
    pub mesh: usize,
    /// The mesh the scene pass draws: `mesh`, or its copy with transferred shading normals
    /// (`scene::normal_transfer`; the hulls, silhouettes and shadow maps draw `mesh`).
    pub shading_mesh: usize,
    pub material: usize,
    pub model: Mat4,
    pub world_min: Vec3,
    pub world_max: Vec3,
    pub normal_mapping: bool,
    /// The scene hides it (drawn never, culled or not).
    pub hidden: bool,
    pub cast_shadows: bool,
    pub receive_shadows: bool,
    /// Some shadowed point / spot light reaches it (else its pipeline leaves those lookups out:
    /// the light gives it nothing, shadowed or not).
    pub point_shadowed: bool,
    pub spot_shadowed: bool,
    /// Its material's line in the edge detector: linear colour and width (0: none of its own).
    pub line: [f32; 4],
    /// Which wide outline pass outlines it (see `Object::outline_group`).
    pub outline_group: u32,
    /// Which lights light it and shadow it (`scene::linking`).
    pub links: Links,
}

pub struct GpuScene {
    pub meshes: Vec<GpuMesh>,
    pub materials: Vec<GpuMaterial>,
    pub objects: Vec<GpuObject>,
    pub object_buffer: wgpu::Buffer,
    pub object_bind_group: wgpu::BindGroup,
    pub frame_buffer: wgpu::Buffer,
    pub frame_bind_group: wgpu::BindGroup,
    pub light_counts: [u32; 3],
    pub attenuation_row: u32,
    pub ramp_rows: u32,
    /// Each object's hair-shadow flags (`uniforms::HairObject`), when some material casts the
    /// hair shadow and some receives it (the hair shadow pass draws only then).
    pub hair: Option<wgpu::Buffer>,
    /// The ramp atlas (each ramp's rows, in the scene's ramp-name order).
    ramp_atlas: wgpu::TextureView,
    /// The materials' albedo and normal maps (each once; the bind groups hold them too).
    textures: Vec<wgpu::TextureView>,
    /// Which ramp each atlas row holds (`SceneAssets::ramp_rows` when it was built), and each
    /// ramp's second axis (the material uniforms hold them).
    ramp_layout: Vec<String>,
    ramp_axes: Vec<Option<RampAxis>>,
    /// The smallest attenuation the attenuation ramp turns into light (what the objects' reach
    /// flags were computed with).
    attenuation_floor: f32,
    /// Per object id, the post chain's `scene_objects` (Rgba32Uint of f32 bits): row 0 each
    /// object's line colour and width, row 1 its outline group. Column 0 is the background.
    pub objects_table: wgpu::TextureView,
    /// The lights' shadow maps (drawn by `ShadowPass`, read by the scene pass).
    pub shadow_maps: ShadowMaps,
    /// Triangles drawn when every object is visible.
    pub triangles: u64,
    /// What the device's limits changed (textures downscaled, ramps beyond the atlas).
    pub warnings: Vec<Diagnostic>,
}

impl GpuScene {
    /// What the scene's GPU side holds: meshes, textures, the shadow maps, uniforms.
    pub fn memory(&self, m: &mut MemoryUse) {
        for mesh in &self.meshes {
            for b in [&mesh.vertices, &mesh.indices, &mesh.hull, &mesh.tint] {
                m.buffer(MemoryKind::Meshes, b);
            }
        }
        for t in self
            .textures
            .iter()
            .chain([&self.ramp_atlas, &self.objects_table])
        {
            m.view(MemoryKind::Textures, t);
        }
        m.view(MemoryKind::ShadowMaps, &self.shadow_maps.array_view);
        m.buffer(MemoryKind::Other, &self.object_buffer);
        if let Some(hair) = &self.hair {
            m.buffer(MemoryKind::Other, hair);
        }
        m.buffer(MemoryKind::Other, &self.frame_buffer);
    }

    /// The scene-pass variant that draws object `index` with shadows on or off.
    pub fn variant(&self, index: usize, shadows: bool) -> Variant {
        let o = &self.objects[index];
        let m = &self.materials[o.material];
        let shadows = shadows && self.shadow_maps.any();
        Variant {
            shadows,
            pcf: shadows && self.shadow_maps.uniform.pcf.iter().any(|bits| *bits != 0),
            point: shadows && o.point_shadowed,
            spot: shadows && o.spot_shadowed,
            feather: m.feather,
            rim: m.rim,
            hatching: m.hatching,
            matcap: m.matcap,
            face_shadow: m.face_shadow,
        }
    }

    /// Every variant this scene may draw with (shadows on and off).
    pub fn variants(&self) -> BTreeSet<Variant> {
        (0..self.objects.len())
            .flat_map(|o| [self.variant(o, true), self.variant(o, false)])
            .collect()
    }

    /// Rewrites the ramp atlas from the assets' baked ramps (same ramps, same rows, new texels):
    /// the cheap path for live ramp painting. False when the atlas's layout changed (a ramp added
    /// or removed, a row added): rebuild the scene instead.
    pub fn update_ramps(&self, gpu: &Gpu, scene: &Scene, assets: &SceneAssets) -> bool {
        if assets.ramp_rows != self.ramp_layout
            || ramp_axes(scene) != self.ramp_axes
            || attenuation_floor(scene, assets) != self.attenuation_floor
        {
            return false;
        }
        let rgba: Vec<u8> = assets.ramp_atlas.iter().flatten().copied().collect();
        gpu.queue.write_texture(
            self.ramp_atlas.texture().as_image_copy(),
            &rgba,
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(4 * RAMP_WIDTH),
                rows_per_image: Some(self.ramp_rows),
            },
            wgpu::Extent3d {
                width: RAMP_WIDTH,
                height: self.ramp_rows,
                depth_or_array_layers: 1,
            },
        );
        true
    }

    pub fn new(gpu: &Gpu, layouts: &SceneLayouts, scene: &Scene, assets: &SceneAssets) -> GpuScene {
        let device = &gpu.device;
        let usage = wgpu::BufferUsages::COPY_DST;
        let mut mesh_index = BTreeMap::new();
        let mut meshes = Vec::new();
        for (path, data) in &assets.meshes {
            mesh_index.insert(path.as_str(), meshes.len());
            meshes.push(GpuMesh::upload(gpu, data));
        }
        // Objects with transferred shading normals draw a copy of their mesh in the scene pass
        // (one per mesh and normals asked for).
        let mut shading_meshes = BTreeMap::new();
        let mut transferred: BTreeMap<(String, String), usize> = BTreeMap::new();
        for (k, o) in scene.objects.iter().enumerate() {
            let (Some(normals), Some(data)) = (&o.shading_normals, assets.meshes.get(&o.mesh))
            else {
                continue;
            };
            let key = (o.mesh.clone(), format!("{normals:?}"));
            let index = *transferred.entry(key).or_insert_with(|| {
                let proxy = normals.proxy_mesh().and_then(|p| assets.meshes.get(p));
                let copy = crate::scene::normal_transfer::transferred(data, normals, proxy);
                meshes.push(GpuMesh::upload(gpu, &copy));
                meshes.len() - 1
            });
            shading_meshes.insert(k, index);
        }

        let linear_repeat = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("GpuScene::material_sampler"),
            address_mode_u: wgpu::AddressMode::Repeat,
            address_mode_v: wgpu::AddressMode::Repeat,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            mipmap_filter: wgpu::MipmapFilterMode::Linear,
            ..Default::default()
        });
        // Ramps: nearest, clamp to edge, no mips (mips would average the bands).
        let ramp_sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("GpuScene::ramp_sampler"),
            ..Default::default()
        });
        // The device's limits, applied before anything is created: a texture over them is
        // downscaled, ramps beyond the atlas's height use the first row; each with a warning.
        let max_side = device.limits().max_texture_dimension_2d;
        let mut warnings = Vec::new();
        let (ramp_view, ramp_rows) = ramp_atlas(gpu, assets, max_side, &mut warnings);
        let ramp_row = |name: &str| {
            Some(assets.ramp_row(name))
                .filter(|r| *r < ramp_rows)
                .unwrap_or(0)
        };
        let (materials, material_index, textures) =
            GpuMaterial::build_all(gpu, layouts, scene, assets, &ramp_row, &mut warnings);

        let placed = (&meshes[..], &mesh_index, &shading_meshes);
        let mut objects = place_objects(scene, placed, &materials, &material_index);
        let objects_table = objects_table(gpu, &objects, max_side);
        let hair = hair_objects(gpu, scene, &objects);
        let (object_buffer, object_bind_group) = object_binding(gpu, layouts, &objects);

        let (lights, light_counts) = LightsUniform::from_lights(&scene.lights);
        let lights_buffer = buffer(
            gpu,
            "GpuScene::lights",
            bytemuck::bytes_of(&lights),
            wgpu::BufferUsages::UNIFORM | usage,
        );
        let casters: Vec<_> = (objects.iter())
            .map(|o| {
                (
                    (o.world_min, o.world_max),
                    o.cast_shadows && !o.hidden,
                    o.links,
                )
            })
            .collect();
        for (kind, i, name) in crate::scene::linking::unknown_names(&scene.lights, &scene.objects) {
            warnings.push(Diagnostic::file(
                "scene",
                Severity::Warning,
                format!("{kind} light {i} links `{name}`, which is no object's name or group"),
                vec!["the light leaves it out of its lights_only / shadows_only".into()],
            ));
        }
        let floor = attenuation_floor(scene, assets);
        let shadow_maps = ShadowMaps::new(gpu, &scene.lights, &casters, floor, &mut warnings);
        for o in &mut objects {
            (o.point_shadowed, o.spot_shadowed) =
                shadow_maps.reached_by((o.world_min, o.world_max));
        }
        let shadows_buffer = buffer(
            gpu,
            "GpuScene::shadows",
            bytemuck::bytes_of(&shadow_maps.uniform),
            wgpu::BufferUsages::UNIFORM | usage,
        );
        let frame = FrameUniforms::new(Mat4::IDENTITY, Mat4::IDENTITY, Vec3::ZERO, 0.1, 1.0);
        let frame_buffer = buffer(
            gpu,
            "GpuScene::frame",
            bytemuck::bytes_of(&frame),
            wgpu::BufferUsages::UNIFORM | usage,
        );
        let frame_bind_group = gpu.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("GpuScene::frame_bind_group"),
            layout: &layouts.frame,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: frame_buffer.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: lights_buffer.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::TextureView(&ramp_view),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: wgpu::BindingResource::Sampler(&ramp_sampler),
                },
                wgpu::BindGroupEntry {
                    binding: 4,
                    resource: wgpu::BindingResource::Sampler(&linear_repeat),
                },
                wgpu::BindGroupEntry {
                    binding: 5,
                    resource: shadows_buffer.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 6,
                    resource: wgpu::BindingResource::TextureView(&shadow_maps.array_view),
                },
                wgpu::BindGroupEntry {
                    binding: 7,
                    resource: wgpu::BindingResource::Sampler(&shadow_maps.sampler),
                },
            ],
        });
        let triangles = objects
            .iter()
            .map(|o| meshes[o.mesh].index_count as u64 / 3)
            .sum();
        let attenuation_row = scene
            .lights
            .attenuation_ramp
            .as_deref()
            .map_or(NO_RAMP, ramp_row);
        GpuScene {
            meshes,
            materials,
            objects,
            object_buffer,
            object_bind_group,
            frame_buffer,
            frame_bind_group,
            light_counts,
            attenuation_row,
            ramp_rows,
            ramp_atlas: ramp_view.clone(),
            textures,
            ramp_layout: assets.ramp_rows.clone(),
            ramp_axes: ramp_axes(scene),
            attenuation_floor: floor,
            objects_table,
            hair,
            shadow_maps,
            triangles,
            warnings,
        }
    }
}

/// The ramp atlas: every ramp's rows, as many as the device holds (the rest use the first row,
/// with a warning), and how many rows it has.
fn ramp_atlas(
    gpu: &Gpu,
    assets: &SceneAssets,
    max_side: u32,
    warnings: &mut Vec<Diagnostic>,
) -> (wgpu::TextureView, u32) {
    let ramp_rows = (assets.ramp_rows.len().max(1) as u32).min(max_side);
    if assets.ramp_rows.len() as u32 > max_side {
        warnings.push(Diagnostic::file(
            "scene",
            Severity::Warning,
            format!(
                "the scene has {} ramps; this GPU's ramp atlas holds {max_side}",
                assets.ramp_rows.len()
            ),
            vec!["materials using the ramps beyond it use the first ramp".into()],
        ));
    }
    let atlas = Image {
        width: RAMP_WIDTH,
        height: ramp_rows,
        rgba: assets
            .ramp_atlas
            .iter()
            .take((RAMP_WIDTH * ramp_rows) as usize)
            .flatten()
            .copied()
            .collect(),
    };
    let ramp_view = upload_image(
        gpu,
        "GpuScene::ramp_atlas",
        &atlas,
        wgpu::TextureFormat::Rgba8Unorm,
        false,
    );
    (ramp_view, ramp_rows)
}

/// Each object's hair-shadow flags, when some material casts the shadow and some receives it.
fn hair_objects(gpu: &Gpu, scene: &Scene, objects: &[GpuObject]) -> Option<wgpu::Buffer> {
    let materials: Vec<&crate::scene::Material> = scene.materials.values().collect();
    let flags: Vec<HairObject> = (objects.iter())
        .map(|o| {
            let m = materials.get(o.material);
            let casts = m.is_some_and(|m| m.casts_hair_shadow);
            let receives = m.and_then(|m| m.hair_shadow.as_ref());
            let color = receives.map_or([1.0; 3], |h| srgb_to_linear(h.color));
            HairObject {
                flags: [
                    casts as u32 as f32,
                    receives.is_some() as u32 as f32,
                    receives.map_or(0.0, |h| h.width),
                    0.0,
                ],
                color: [color[0], color[1], color[2], 1.0],
            }
        })
        .collect();
    let any = |k: usize| flags.iter().any(|f| f.flags[k] > 0.5);
    (any(0) && any(1)).then(|| {
        buffer(
            gpu,
            "GpuScene::hair",
            bytemuck::cast_slice(&flags),
            wgpu::BufferUsages::STORAGE,
        )
    })
}

/// The per-object uniform buffer (one `ObjectUniform` per object, at `OBJECT_STRIDE`; bound at a
/// dynamic offset) and its bind group.
fn object_binding(
    gpu: &Gpu,
    layouts: &SceneLayouts,
    objects: &[GpuObject],
) -> (wgpu::Buffer, wgpu::BindGroup) {
    let object_data: Vec<ObjectUniform> = objects
        .iter()
        .enumerate()
        .map(|(i, o)| {
            ObjectUniform::new(
                o.model,
                o.normal_mapping,
                i as u32 + 1,
                o.receive_shadows,
                o.line,
            )
            .linked(o.links)
        })
        .collect();
    let object_bytes: &[u8] = if object_data.is_empty() {
        &[0; OBJECT_STRIDE as usize]
    } else {
        bytemuck::cast_slice(&object_data)
    };
    let object_buffer = buffer(
        gpu,
        "GpuScene::objects",
        object_bytes,
        wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
    );
    let object_bind_group = gpu.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("GpuScene::object_bind_group"),
        layout: &layouts.object,
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                buffer: &object_buffer,
                offset: 0,
                size: wgpu::BufferSize::new(OBJECT_STRIDE),
            }),
        }],
    });
    (object_buffer, object_bind_group)
}

/// The scene's objects that name a loaded mesh and a known material, with their world bounds
/// (the shadow reach flags are set once the shadow maps are fitted).
/// The scene's meshes on the GPU, their index by path, and each scene object's (by index) mesh
/// with transferred shading normals.
type Placed<'a> = (
    &'a [GpuMesh],
    &'a BTreeMap<&'a str, usize>,
    &'a BTreeMap<usize, usize>,
);

fn place_objects(
    scene: &Scene,
    (meshes, mesh_index, shading_meshes): Placed<'_>,
    materials: &[GpuMaterial],
    material_index: &BTreeMap<&str, usize>,
) -> Vec<GpuObject> {
    let mut objects = Vec::new();
    for (k, o) in scene.objects.iter().enumerate() {
        let (Some(&mesh), Some(&material)) = (
            mesh_index.get(o.mesh.as_str()),
            material_index.get(o.material.as_str()),
        ) else {
            continue;
        };
        let model = o.transform();
        let (world_min, world_max) =
            super::cull::transform_aabb(model, meshes[mesh].min, meshes[mesh].max);
        let normal_mapping = materials[material].normal_mapping && meshes[mesh].has_tangents;
        let line = (scene
            .materials
            .get(&o.material)
            .and_then(|m| m.line.as_ref()))
        .map_or([0.0; 4], |l| {
            let c = srgb_to_linear(l.color);
            [c[0], c[1], c[2], l.width]
        });
        objects.push(GpuObject {
            links: crate::scene::linking::links(&scene.lights, o),
            line,
            outline_group: o.outline_group,
            mesh,
            shading_mesh: shading_meshes.get(&k).copied().unwrap_or(mesh),
            material,
            model,
            world_min,
            world_max,
            normal_mapping,
            hidden: !o.visible,
            cast_shadows: o.cast_shadows,
            receive_shadows: o.receive_shadows,
            point_shadowed: false,
            spot_shadowed: false,
        });
    }
    objects
}

/// The post chain's per-object table (`GpuScene::objects_table`); objects beyond the device's
/// texture width get none (their lines take the pass's own colour, they join no outline group).
fn objects_table(gpu: &Gpu, objects: &[GpuObject], max_side: u32) -> wgpu::TextureView {
    let width = (objects.len() as u32 + 1).min(max_side);
    let mut rows = vec![[0u32; 4]; 2 * width as usize];
    for (i, o) in objects.iter().take(width as usize - 1).enumerate() {
        rows[i + 1] = o.line.map(f32::to_bits);
        rows[width as usize + i + 1] = [(o.outline_group as f32).to_bits(), 0, 0, 0];
    }
    let texture = gpu.create_texture(&wgpu::TextureDescriptor {
        label: Some("GpuScene::objects_table"),
        size: wgpu::Extent3d {
            width,
            height: 2,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba32Uint,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    gpu.queue.write_texture(
        texture.as_image_copy(),
        bytemuck::cast_slice(&rows),
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(16 * width),
            rows_per_image: Some(2),
        },
        texture.size(),
    );
    texture.create_view(&Default::default())
}

/// The smallest attenuation that gives any light through the scene's attenuation ramp: where its
/// baked row turns non-zero (0: it is lit from the start, so the light reaches everywhere). With
/// no ramp (the identity), 1/1024: below it a light adds less than a tenth of an 8-bit step.
fn attenuation_floor(scene: &Scene, assets: &SceneAssets) -> f32 {
    let Some(name) = scene.lights.attenuation_ramp.as_deref() else {
        return 1.0 / 1024.0;
    };
    let first = assets.ramp_row(name) as usize * RAMP_WIDTH as usize;
    let row = assets
        .ramp_atlas
        .get(first..first + RAMP_WIDTH as usize)
        .unwrap_or(&[]);
    match row.iter().position(|t| t[..3] != [0, 0, 0]) {
        Some(i) => i as f32 / RAMP_WIDTH as f32,
        None => f32::MAX,
    }
}

/// Each ramp's second axis, in name order.
fn ramp_axes(scene: &Scene) -> Vec<Option<RampAxis>> {
    scene.ramps.values().map(|r| r.axis).collect()
}
