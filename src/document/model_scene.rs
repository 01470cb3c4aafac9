//! The scene a glTF / GLB / VRM model opens in (`toonbox robot.glb`, `render --mesh robot.glb`):
//! one object per placed primitive with its node's world transform, one material per glTF material
//! (base colour or texture, normal map; VRM's MToon as a two-band ramp, feather, rim and inverted
//! hull), the model's own lights and cameras when it has them, else the `--mesh` light rig, and the
//! framing camera first.

use std::collections::BTreeMap;

use glam::{EulerRot, Vec3};

use super::source::{framing_camera, model_object, model_rig};
use crate::color::linear_to_srgb;
use crate::scene::gltf::{self, GltfModel, MToon, ModelLight, OutlineMode};
use crate::scene::lines::{Outline, OutlineSpace};
use crate::scene::ramp::{Ramp, RampMode, Stop};
use crate::scene::shading::{Matcap, MatcapBlend, Rim};
use crate::scene::{
    Albedo, Attenuation, Camera, Directional, Material, Object, Point, Scene, Spot,
};

/// Screen-space MToon outline widths are fractions of the screen's height; toonbox's are pixels.
/// They are converted at this height (a 720p frame).
const MTOON_SCREEN_HEIGHT: f32 = 720.0;

fn srgb(c: [f32; 3]) -> [f32; 3] {
    c.map(|v| linear_to_srgb(v.clamp(0.0, 1.0)))
}

/// The toonbox material for glTF material `m` of `file`, and its MToon ramp if it has one.
fn material_for(
    file: &str,
    m: &gltf::ModelMaterial,
    base: &Material,
    ramp_name: &str,
) -> (Material, Option<Ramp>) {
    let albedo = match &m.base_color_texture {
        Some(key) => Albedo::Texture(gltf::part_key(file, key)),
        None => Albedo::Color(srgb([m.base_color[0], m.base_color[1], m.base_color[2]])),
    };
    let mut material = Material {
        albedo,
        normal_map: m.normal_texture.as_ref().map(|k| gltf::part_key(file, k)),
        normal_mapping: m.normal_texture.is_some(),
        ..base.clone()
    };
    let Some(mtoon) = &m.mtoon else {
        return (material, None);
    };
    if let Some(key) = &m.matcap_texture {
        material.matcap = Some(Matcap {
            texture: gltf::part_key(file, key),
            mask: None,
            blend: MatcapBlend::Add,
            strength: 1.0,
            color: srgb(mtoon.matcap_factor),
        });
    }
    let (ramp, feather) = mtoon_ramp(mtoon);
    material.ramp = ramp_name.to_string();
    material.feather = feather;
    material.ks = 0.0;
    material.specular_ramp = None;
    if mtoon.rim_color.iter().any(|&c| c > 0.0) {
        material.rim = Some(Rim {
            color: srgb(mtoon.rim_color),
            power: mtoon.rim_fresnel_power.max(0.01),
            width: (0.5 + mtoon.rim_lift).clamp(0.05, 1.0),
            ramp: None,
            mask: Default::default(),
        });
    }
    material.outline = match mtoon.outline {
        OutlineMode::None => None,
        OutlineMode::World(width) => Some(Outline {
            width,
            color: srgb(mtoon.outline_color),
            space: OutlineSpace::World,
            ..Outline::default()
        }),
        OutlineMode::Screen(fraction) => Some(Outline {
            width: fraction * MTOON_SCREEN_HEIGHT,
            color: srgb(mtoon.outline_color),
            space: OutlineSpace::Screen,
            ..Outline::default()
        }),
    };
    (material, Some(ramp))
}

/// MToon's shade/lit transition as a two-band ramp and a feather. MToon mixes shade into lit by
/// `linearstep(-1 + toony, 1 - toony, N·L + shift)`: the bands meet where N·L = −shift (on the
/// ramp's 0..1 coordinate, clamped), over a width of 2·(1 − toony). The shade band's value is the
/// shade colour over the lit one, since toonbox multiplies the albedo (the lit colour) by the ramp.
pub fn mtoon_ramp(m: &MToon) -> (Ramp, f32) {
    let ratio = |i: usize| {
        if m.lit[i] > 1e-4 {
            (m.shade[i] / m.lit[i]).clamp(0.0, 4.0)
        } else {
            m.shade[i].clamp(0.0, 1.0)
        }
    };
    let boundary = (-m.shading_shift).clamp(0.0, 0.99).max(1e-3);
    let ramp = Ramp::new(
        RampMode::Step,
        vec![
            Stop {
                at: 0.0,
                value: [ratio(0), ratio(1), ratio(2)],
            },
            Stop {
                at: boundary,
                value: [1.0; 3],
            },
        ],
    );
    let feather = (2.0 * (1.0 - m.shading_toony)).clamp(0.0, 1.0);
    (ramp, feather)
}

/// Names made unique in linear time: `take("a")` gives `a`, then `a 2`, `a 3`, … Each base name
/// remembers the next suffix to try, so 65,536 nodes of one name cost 65,536 steps, not 65,536².
#[derive(Default)]
pub(super) struct UniqueNames {
    taken: std::collections::HashSet<String>,
    next_suffix: std::collections::HashMap<String, u64>,
}

impl UniqueNames {
    /// Names already in use (a scene's objects, say): `take` never returns one of them.
    pub fn with_taken(names: impl IntoIterator<Item = String>) -> UniqueNames {
        UniqueNames {
            taken: names.into_iter().collect(),
            next_suffix: Default::default(),
        }
    }

    /// `name` if it is free, else `name N` for the smallest N ≥ 2 not tried before; now taken.
    pub fn take(&mut self, name: &str) -> String {
        if self.taken.insert(name.to_string()) {
            return name.to_string();
        }
        let next = self.next_suffix.entry(name.to_string()).or_insert(2);
        loop {
            let candidate = format!("{name} {next}");
            *next += 1;
            if self.taken.insert(candidate.clone()) {
                return candidate;
            }
        }
    }
}

/// What a model adds to a scene: its materials (with their MToon ramps) and one object per placed
/// primitive.
pub(super) struct ModelParts {
    pub ramps: BTreeMap<String, Ramp>,
    pub materials: BTreeMap<String, Material>,
    pub objects: Vec<Object>,
}

/// The materials, ramps and objects of model `file` (project-relative). Material names are unique
/// and never `model` (the rig's default material, which primitives without one use); `base` is
/// the material the glTF ones start from.
pub(super) fn model_parts(file: &str, model: &GltfModel, base: &Material) -> ModelParts {
    let mut parts = ModelParts {
        ramps: BTreeMap::new(),
        materials: BTreeMap::new(),
        objects: Vec::new(),
    };
    let mut names = UniqueNames::with_taken(["model".to_string()]);
    let mut material_keys = Vec::new();
    for m in &model.materials {
        let key = names.take(&m.name);
        let ramp_name = format!("{key} (MToon)");
        let (material, ramp) = material_for(file, m, base, &ramp_name);
        if let Some(ramp) = ramp {
            parts.ramps.insert(ramp_name, ramp);
        }
        parts.materials.insert(key.clone(), material);
        material_keys.push(key);
    }
    let mut object_names = UniqueNames::default();
    for instance in &model.instances {
        let (scale, rotation, position) = instance.world.to_scale_rotation_translation();
        let (y, x, z) = rotation.to_euler(EulerRot::YXZ);
        let material = (instance.material)
            .and_then(|i| material_keys.get(i).cloned())
            .unwrap_or_else(|| "model".to_string());
        parts.objects.push(Object {
            name: object_names.take(&instance.name),
            mesh: gltf::part_key(file, &instance.mesh),
            material,
            position,
            rotation_deg: Vec3::new(x.to_degrees(), y.to_degrees(), z.to_degrees()),
            scale,
            ..model_object()
        });
    }
    parts
}

/// The scene for model `file` (project-relative); `assets::load_with_model` takes its parts from
/// the model already read.
pub(super) fn scene_for_model(file: &str, model: &GltfModel) -> Scene {
    let mut points = Vec::new();
    for instance in &model.instances {
        if let Some(mesh) = model.meshes.get(&instance.mesh) {
            points.extend(
                (mesh.vertices.iter())
                    .map(|v| instance.world.transform_point3(Vec3::from(v.position))),
            );
        }
    }
    let (min, max) = match points.is_empty() {
        true => (Vec3::splat(-1.0), Vec3::ONE),
        false => points.iter().fold(
            (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
            |(lo, hi), p| (lo.min(*p), hi.max(*p)),
        ),
    };
    let camera = framing_camera(&points, 16.0 / 9.0);
    // glTF's default material is white.
    let mut scene = model_rig(&camera, min, max, [1.0; 3]);
    let parts = model_parts(file, model, &scene.materials["model"]);
    scene.ramps.extend(parts.ramps);
    scene.materials.extend(parts.materials);
    scene.objects = parts.objects;

    if !model.lights.is_empty() {
        add_model_lights(&mut scene, &model.lights);
    }
    let reach = (max - min).length().max(1.0);
    let centre = (min + max) * 0.5;
    let mut camera_names = UniqueNames::with_taken(scene.cameras.iter().map(|c| c.name.clone()));
    for c in &model.cameras {
        let distance = (centre - c.eye).dot(c.forward).max(reach * 0.1);
        scene.cameras.push(Camera {
            name: camera_names.take(&c.name),
            eye: c.eye,
            target: c.eye + c.forward * distance,
            fov_y_deg: c.fov_y_deg,
            near: c.near,
            far: c.far,
        });
    }

    scene
}

/// The model's `KHR_lights_punctual` lights in place of the rig's (the rig's ambient stays). Their
/// photometric intensities (lux, candela) are scaled so the brightest is 1, toonbox's usual range.
fn add_model_lights(scene: &mut Scene, lights: &[ModelLight]) {
    let intensity = |l: &ModelLight| match l {
        ModelLight::Directional { intensity, .. }
        | ModelLight::Point { intensity, .. }
        | ModelLight::Spot { intensity, .. } => *intensity,
    };
    let brightest = lights.iter().map(intensity).fold(0.0f32, f32::max);
    let scale = if brightest > 1.0 {
        1.0 / brightest
    } else {
        1.0
    };
    let attenuation = |range: Option<f32>| match range {
        // Falls to about a tenth at the light's range.
        Some(r) if r > 0.0 => Attenuation {
            kc: 1.0,
            kl: 0.0,
            kq: 9.0 / (r * r),
        },
        _ => Attenuation::default(),
    };
    scene.lights.directional.clear();
    scene.lights.point.clear();
    scene.lights.spot.clear();
    for light in lights {
        match light {
            ModelLight::Directional {
                direction,
                color,
                intensity,
            } => scene.lights.directional.push(Directional {
                lights_only: Vec::new(),
                shadows_only: Vec::new(),
                direction: *direction,
                color: srgb(*color),
                intensity: intensity * scale,
                shadows: true,
                shadow_map: Default::default(),
            }),
            ModelLight::Point {
                position,
                color,
                intensity,
                range,
            } => scene.lights.point.push(Point {
                lights_only: Vec::new(),
                shadows_only: Vec::new(),
                position: *position,
                color: srgb(*color),
                intensity: intensity * scale,
                attenuation: attenuation(*range),
                shadows: false,
                shadow_map: Default::default(),
            }),
            ModelLight::Spot {
                position,
                direction,
                color,
                intensity,
                range,
                outer_cone_deg,
            } => scene.lights.spot.push(Spot {
                lights_only: Vec::new(),
                shadows_only: Vec::new(),
                position: *position,
                direction: *direction,
                color: srgb(*color),
                intensity: intensity * scale,
                attenuation: attenuation(*range),
                exponent: 2.0,
                cone_deg: outer_cone_deg.clamp(1.0, 89.0),
                shadows: false,
                shadow_map: Default::default(),
            }),
        }
    }
}
