//! Where a document's scene comes from: a scene file, the built-in islands, or one model shown alone
//! (`--mesh`: framed, with a default light rig).

use std::path::{Path, PathBuf};

use glam::Vec3;

use super::{Document, OpenError};
use crate::project::Project;
use crate::scene::assets::{self, SceneAssets};
use crate::scene::model::{ModelFormat, unknown_format};
use crate::scene::obj::LoadedObj;
use crate::scene::{
    Albedo, Ambient, Attenuation, Camera, Directional, Lights, Material, Object, Point, Ramp,
    Scene, Spot,
};

/// Where a document's scene comes from.
#[derive(Debug, Clone, Default)]
pub struct SceneSource {
    /// A scene file; none = the built-in islands.
    pub scene: Option<PathBuf>,
    /// Render this model (OBJ, glTF, GLB, VRM) alone, framed, with the default light rig
    /// (overrides `scene`).
    pub mesh: Option<PathBuf>,
    /// Let the scene read files outside its project folder.
    pub allow_outside: bool,
}

/// A camera that frames `points` (a model's vertices) for a frame of `aspect` (width / height),
/// looking from the front-right, slightly above: their projection is centred and its larger share
/// of the frame's width or height is `FRAMED_SHARE`, whatever the model's shape, so a long thin model
/// fills the frame as a round one does and touches no edge. The points themselves are projected,
/// not their bounding box's corners, whose projection reaches well past a rounded model's. Over
/// `FRAMING_POINTS` points, an even sample of them and the extreme point of each axis.
pub fn framing_camera(points: &[Vec3], aspect: f32) -> Camera {
    let aspect = if aspect.is_finite() && aspect > 0.0 {
        aspect
    } else {
        16.0 / 9.0
    };
    let finite: Vec<Vec3> = points.iter().copied().filter(|p| p.is_finite()).collect();
    let (min, max) = if finite.is_empty() {
        (Vec3::splat(-1.0), Vec3::splat(1.0))
    } else {
        finite.iter().fold((Vec3::MAX, Vec3::MIN), |(lo, hi), p| {
            (lo.min(*p), hi.max(*p))
        })
    };
    let centre = (min + max) * 0.5;
    let radius = ((max - min).length() * 0.5).max(1e-3);
    let fov_y_deg: f32 = 35.0;
    let direction = Vec3::new(0.55, 0.35, 1.0).normalize();
    let corners = framing_sample(&finite, min, max);
    // Far enough that the whole bounding sphere is in view, then moved in (or out) and across
    // until the box's projection is centred at the share wanted.
    let mut distance = radius / (fov_y_deg.to_radians() * 0.5).sin() * 1.05;
    let mut target = centre;
    let camera_at = |target: Vec3, distance: f32| {
        let eye = target + direction * distance;
        let depth = |p: &Vec3| (p - eye).dot(-direction);
        let nearest = corners.iter().map(depth).fold(f32::MAX, f32::min);
        let farthest = corners.iter().map(depth).fold(f32::MIN, f32::max);
        Camera {
            name: "framed".into(),
            eye,
            target,
            fov_y_deg,
            near: (nearest * 0.5).max(distance * 1e-3),
            far: (farthest * 1.5).max(distance + radius * 2.0),
        }
    };
    // The box's projection (NDC bounds) from `target` at `distance`; none while a corner is not
    // in front of the eye.
    let projected = |target: Vec3, distance: f32| {
        let camera = camera_at(target, distance);
        let view_proj = camera.projection(aspect) * camera.view();
        let (mut lo, mut hi) = (glam::Vec2::splat(f32::MAX), glam::Vec2::splat(f32::MIN));
        for c in &corners {
            let clip = view_proj * c.extend(1.0);
            if clip.w <= 1e-6 * distance {
                return None;
            }
            let ndc = clip.truncate().truncate() / clip.w;
            lo = lo.min(ndc);
            hi = hi.max(ndc);
        }
        Some((lo, hi, camera))
    };
    for _ in 0..4 {
        // The distance whose projection spans the share wanted (it shrinks as the eye backs away):
        // bisect between the eye touching the box and far beyond it.
        let (mut near, mut far) = (0.0, distance * 64.0 + radius * 64.0);
        for _ in 0..48 {
            let mid = 0.5 * (near + far);
            match projected(target, mid) {
                Some((lo, hi, _)) if ((hi - lo) * 0.5).max_element() < FRAMED_SHARE => far = mid,
                _ => near = mid,
            }
        }
        distance = far;
        // Then move the target across so the projection is centred.
        let Some((lo, hi, camera)) = projected(target, distance) else {
            break;
        };
        let offset = (hi + lo) * 0.5;
        let depth = (centre - camera.eye).dot(-direction).max(1e-6);
        let half_height = depth * (fov_y_deg.to_radians() * 0.5).tan();
        let to_world = camera.view().inverse();
        let right = to_world.transform_vector3(Vec3::X);
        let up = to_world.transform_vector3(Vec3::Y);
        target += right * offset.x * half_height * aspect + up * offset.y * half_height;
    }
    camera_at(target, distance)
}

/// At most this many points are projected while framing.
const FRAMING_POINTS: usize = 20_000;

/// What `framing_camera` projects: every point, or over `FRAMING_POINTS` an even sample and the
/// points at each axis's extremes; the box's corners where there are no points.
fn framing_sample(points: &[Vec3], min: Vec3, max: Vec3) -> Vec<Vec3> {
    if points.is_empty() {
        return (0..8)
            .map(|i| {
                let pick = |bit: usize, lo: f32, hi: f32| if i & bit == 0 { lo } else { hi };
                Vec3::new(
                    pick(1, min.x, max.x),
                    pick(2, min.y, max.y),
                    pick(4, min.z, max.z),
                )
            })
            .collect();
    }
    if points.len() <= FRAMING_POINTS {
        return points.to_vec();
    }
    let stride = points.len().div_ceil(FRAMING_POINTS);
    let mut sample: Vec<Vec3> = points.iter().step_by(stride).copied().collect();
    for axis in 0..3 {
        let by_axis = |a: &&Vec3, b: &&Vec3| a[axis].total_cmp(&b[axis]);
        sample.extend(points.iter().min_by(by_axis).copied());
        sample.extend(points.iter().max_by(by_axis).copied());
    }
    sample
}

/// How much of the frame's width or height (the tighter) a framed model spans.
pub const FRAMED_SHARE: f32 = 0.72;

/// Opens what `source` names (see `Document::open`).
pub(super) fn open(source: &SceneSource) -> Result<Document, OpenError> {
    if let Some(mesh) = &source.mesh {
        return open_mesh(mesh, source.allow_outside);
    }
    if let Some(path) = &source.scene {
        // A model named where a scene is expected opens as `--mesh` does; another extension is
        // refused by name rather than parsed as RON.
        if ModelFormat::is_model(path) {
            return open_mesh(path, source.allow_outside);
        }
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        if ext.is_some_and(|e| e != "ron") {
            return Err(OpenError::Scene(unknown_format(path)));
        }
    }
    let Some(path) = &source.scene else {
        let project = Project::builtin();
        let scene = Scene::builtin();
        let assets = assets::load(&scene, &project);
        return Ok(Document::new(scene, project, assets));
    };
    let (scene, text) = Scene::load_with_text(path).map_err(|e| OpenError::Scene(e.to_string()))?;
    let project = Project::for_file(path).allow_outside(source.allow_outside);
    let assets = assets::load(&scene, &project);
    assets::check_placed(&path.display().to_string(), &scene, &assets).map_err(OpenError::Scene)?;
    let mut doc = Document::new(scene, project, assets);
    doc.set_file(path, crate::files::content_hash(text.as_bytes()))?;
    Ok(doc)
}

/// The scene `--mesh` renders: the OBJ alone, toon-shaded, framed, with a default light rig. The
/// model's folder is its project; `allow_outside` lets it (and what it names) lead out of it, a
/// link included.
fn open_mesh(mesh: &Path, allow_outside: bool) -> Result<Document, OpenError> {
    let format = ModelFormat::of(mesh).ok_or_else(|| OpenError::Mesh(unknown_format(mesh)))?;
    let dir = mesh
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = mesh
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .ok_or_else(|| OpenError::Mesh(format!("{}: not a file", mesh.display())))?;
    let project = Project::at(dir).allow_outside(allow_outside);
    let failed =
        |d: crate::diagnostic::Diagnostic| OpenError::Mesh(d.location() + ": " + &d.message);
    match format {
        ModelFormat::Obj => {
            // The scene made for it has no normal maps (an MTL's are not read).
            let loaded = assets::load_mesh(&project, &name, false).map_err(failed)?;
            Ok(Document::for_mesh(project, name, loaded))
        }
        ModelFormat::Gltf | ModelFormat::Vrm => {
            let model = assets::load_model(&project, &name).map_err(failed)?;
            let scene = super::model_scene::scene_for_model(&name, &model);
            let skipped_cameras = model.skipped_cameras.clone();
            let assets = assets::load_with_model(&scene, &project, &name, model);
            let mut doc = Document::new(scene, project, assets);
            doc.skipped_cameras = skipped_cameras;
            Ok(doc)
        }
    }
}

impl Document {
    /// The camera that frames every mesh of the scene for a frame of `aspect` (what `--mesh`
    /// renders from once the output's size is known); none without meshes.
    pub fn framed_camera(&self, aspect: f32) -> Option<Camera> {
        let meshes = &self.assets().meshes;
        let mut points = Vec::new();
        for object in &self.scene().objects {
            if let Some(mesh) = meshes.get(&object.mesh) {
                let to_world = object.transform();
                points.extend(
                    (mesh.vertices.iter())
                        .map(|v| to_world.transform_point3(Vec3::from(v.position))),
                );
            }
        }
        if points.is_empty() {
            return None;
        }
        Some(framing_camera(&points, aspect))
    }

    /// A scene showing one already-loaded mesh, framed, with the default light rig (what `--mesh`
    /// renders; the benchmark uses it for generated meshes).
    pub fn for_mesh(project: Project, name: String, loaded: LoadedObj) -> Document {
        let (min, max) = (loaded.mesh.min, loaded.mesh.max);
        let points: Vec<Vec3> = (loaded.mesh.vertices.iter())
            .map(|v| Vec3::from(v.position))
            .collect();
        let camera = framing_camera(&points, 16.0 / 9.0);
        let albedo = if loaded.materials.is_empty() {
            loaded.diffuse.unwrap_or([0.95, 0.62, 0.35])
        } else {
            [0.95, 0.62, 0.35]
        };
        let mut scene = model_rig(&camera, min, max, albedo);
        scene.objects.push(Object {
            name: name.clone(),
            mesh: name.clone(),
            // (the mesh itself is already loaded: see `preloaded` below)
            material: "model".into(),
            ..model_object()
        });
        let (scene, meshes) = split_by_material(scene, &name, &loaded);
        // The mesh is already loaded (its bounds framed the camera): hand it over instead of
        // reading and processing the file a second time.
        let preloaded = SceneAssets {
            warnings: loaded
                .warnings
                .iter()
                .map(|w| assets::mesh_warning(&name, w))
                .collect(),
            meshes,
            ..Default::default()
        };
        let assets = assets::load_with(&scene, &project, preloaded);
        Document::new(scene, project, assets)
    }
}

/// The `--mesh` scene with one object per MTL material group (`usemtl`), each with a material of
/// its own (the default one, with the group's `Kd` colour or `map_Kd` texture), and the meshes
/// those objects name. Without materials: the scene as it is, the whole mesh under `name`.
fn split_by_material(
    mut scene: Scene,
    name: &str,
    loaded: &LoadedObj,
) -> (
    Scene,
    std::collections::BTreeMap<String, crate::scene::mesh::MeshData>,
) {
    let whole = || [(name.to_string(), loaded.mesh.clone())].into();
    if loaded.materials.is_empty()
        || loaded.triangle_materials.len() * 3 != loaded.mesh.indices.len()
    {
        return (scene, whole());
    }
    let (Some(base), Some(template)) = (
        scene.materials.get("model").cloned(),
        scene.objects.first().cloned(),
    ) else {
        return (scene, whole());
    };
    let mut groups: Vec<Option<usize>> = loaded.triangle_materials.clone();
    groups.sort();
    groups.dedup();
    let mut meshes = std::collections::BTreeMap::new();
    scene.objects.clear();
    for group in groups {
        let (material, object) = match group.and_then(|m| loaded.materials.get(m)) {
            Some(m) => {
                let albedo = match (&m.diffuse_texture, m.diffuse) {
                    (Some(texture), _) => Albedo::Texture(texture.clone()),
                    (None, Some(kd)) => Albedo::Color(kd),
                    (None, None) => base.albedo.clone(),
                };
                let key = format!("mtl {}", m.name);
                scene.materials.insert(
                    key.clone(),
                    Material {
                        albedo,
                        ..base.clone()
                    },
                );
                (key, format!("{name} ({})", m.name))
            }
            None => ("model".to_string(), name.to_string()),
        };
        let mesh_key = format!("{name}#{}", meshes.len());
        let mesh = loaded
            .mesh
            .subset(|t| loaded.triangle_materials[t] == group);
        meshes.insert(mesh_key.clone(), mesh);
        scene.objects.push(Object {
            name: object,
            mesh: mesh_key,
            material,
            ..template.clone()
        });
    }
    (scene, meshes)
}

/// The default placement of a model's object (at the origin, casting and receiving shadows).
pub(super) fn model_object() -> Object {
    Object {
        groups: Vec::new(),
        shading_normals: None,
        name: String::new(),
        mesh: String::new(),
        material: "model".into(),
        position: Vec3::ZERO,
        rotation_deg: Vec3::ZERO,
        scale: Vec3::ONE,
        visible: true,
        cast_shadows: true,
        receive_shadows: true,
        outline_group: 0,
    }
}

/// The scene a model opens in, without its objects: `camera`, a light rig scaled to the model's
/// bounds `min..max`, the toon and highlight ramps, one `model` material of `albedo` (sRGB), no
/// sky, the built-in post chain.
pub(super) fn model_rig(camera: &Camera, min: Vec3, max: Vec3, albedo: [f32; 3]) -> Scene {
    let (ramps, materials) = model_look(albedo);
    let size = (max - min).length().max(1e-3);
    let centre = (min + max) * 0.5;
    Scene {
        cameras: vec![camera.clone()],
        lights: Lights {
            ambient: Ambient {
                color: [0.55, 0.6, 0.8],
                intensity: 0.35,
            },
            directional: vec![Directional {
                lights_only: Vec::new(),
                shadows_only: Vec::new(),
                direction: Vec3::new(-0.5, -0.8, -0.6),
                color: [1.0, 0.97, 0.9],
                intensity: 0.9,
                shadows: true,
                shadow_map: Default::default(),
            }],
            point: vec![Point {
                lights_only: Vec::new(),
                shadows_only: Vec::new(),
                position: camera.eye + Vec3::new(-size, 0.2 * size, 0.0),
                color: [0.6, 0.7, 1.0],
                intensity: 0.3,
                attenuation: Attenuation::default(),
                shadows: false,
                shadow_map: Default::default(),
            }],
            spot: vec![Spot {
                lights_only: Vec::new(),
                shadows_only: Vec::new(),
                position: centre + Vec3::new(0.0, size, -size),
                direction: Vec3::new(0.0, -1.0, 1.0),
                color: [1.0, 0.9, 0.8],
                intensity: 0.3,
                attenuation: Attenuation::default(),
                exponent: 4.0,
                cone_deg: 40.0,
                shadows: false,
                shadow_map: Default::default(),
            }],
            attenuation_ramp: None,
        },
        ramps,
        materials,
        objects: Vec::new(),
        sky: None,
        // The full final look, outlines included (`--view lit` is the bare shading).
        post: Scene::builtin().post,
        silhouettes: Default::default(),
    }
}

/// The look a model gets: the `toon` and `highlight` ramps and one `model` material of `albedo`
/// (sRGB).
pub(super) fn model_look(
    albedo: [f32; 3],
) -> (
    std::collections::BTreeMap<String, Ramp>,
    std::collections::BTreeMap<String, Material>,
) {
    let ramps = [
        ("toon".to_string(), Ramp::bands(&[0.15, 0.55, 1.0])),
        ("highlight".to_string(), Ramp::bands(&[0.0, 0.0, 1.0])),
    ]
    .into();
    let materials = [(
        "model".to_string(),
        Material {
            albedo: Albedo::Color(albedo),
            normal_map: None,
            normal_mapping: false,
            ka: 1.0,
            kd: 1.0,
            ks: 0.4,
            shininess: 24.0,
            ramp: "toon".into(),
            specular_ramp: Some("highlight".into()),
            shading_shift: 0.0,
            specular_shift: 0.0,
            feather: 0.0,
            rim: None,
            outline: None,
            line: None,
            hatching: None,
            light_color: Default::default(),
            matcap: None,
            face_shadow: None,
            casts_hair_shadow: false,
            hair_shadow: None,
        },
    )]
    .into();
    (ramps, materials)
}
