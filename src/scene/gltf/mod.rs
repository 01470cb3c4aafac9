//! glTF 2.0 import: `.gltf` (JSON, with data URIs or files beside it), `.glb` and `.vrm` (a GLB
//! whose materials may be MToon), read into toonbox meshes, materials, object placements, lights and
//! cameras (`GltfModel`). The `gltf` crate parses and validates the document; this module reads every
//! byte itself, through a caller-given `read_beside` (the project's path guard), and checks every
//! accessor against its buffer first, so a hostile file gets an error naming its JSON path
//! (`meshes[2].primitives[0].indices`) and never a panic.
//!
//! Layout: `resources` (the GLB container, buffers, images), `checks` (accessor bounds and types),
//! `primitive` (a primitive into a `MeshData`), `mtoon` (VRM's MToon parameters).
//!
//! A scene names what it uses of a model by the file and the JSON path of the part:
//! `assets/meshes/robot.glb#meshes[0].primitives[1]` for a mesh, `…#images[2]` for a texture
//! (see `part_key`).

mod checks;
mod mtoon;
mod primitive;
mod resources;
mod values;

use std::collections::BTreeMap;
use std::sync::Arc;

use glam::{Mat4, Quat, Vec3};

use super::decoded::SceneImages;
use super::image::Image;
use super::mesh::MeshData;
pub use mtoon::{MToon, OutlineMode};
pub use resources::glb;
pub use values::{MAX_PLACED_TRIANGLES, MAX_VERTICES};

/// A glTF problem: the JSON path of the offending part (empty for the whole file) and what was
/// expected.
#[derive(Debug, Clone, PartialEq)]
pub struct GltfError {
    pub json_path: String,
    pub message: String,
}

impl GltfError {
    pub(crate) fn at(json_path: impl Into<String>, message: impl Into<String>) -> GltfError {
        GltfError {
            json_path: json_path.into(),
            message: message.into(),
        }
    }
}

impl std::fmt::Display for GltfError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.json_path.is_empty() {
            f.write_str(&self.message)
        } else {
            write!(f, "{}: {}", self.json_path, self.message)
        }
    }
}

/// The most triangles one model may have in all (a 1M-triangle character is large).
pub const MAX_TRIANGLES: usize = 16 << 20;
/// The most elements one accessor may hold.
pub const MAX_ACCESSOR_COUNT: usize = 64 << 20;
/// The most node placements of meshes.
pub const MAX_INSTANCES: usize = 65_536;

/// A material as the model gives it (colours linear, as glTF's are).
#[derive(Debug, Clone, Default)]
pub struct ModelMaterial {
    pub name: String,
    /// `baseColorFactor`, linear RGBA.
    pub base_color: [f32; 4],
    /// The base colour texture's key in `GltfModel::images` (the factor already multiplied in when
    /// it is not white).
    pub base_color_texture: Option<String>,
    /// The normal map's key in `GltfModel::images`.
    pub normal_texture: Option<String>,
    /// VRM's MToon parameters, for a VRM material.
    pub mtoon: Option<MToon>,
    /// The MToon MatCap's key in `GltfModel::images`.
    pub matcap_texture: Option<String>,
}

/// One primitive placed by one node.
#[derive(Debug, Clone)]
pub struct Instance {
    /// The node's name, or `node N`.
    pub name: String,
    /// The primitive's key in `GltfModel::meshes`.
    pub mesh: String,
    /// Index into `GltfModel::materials`; none: glTF's default material.
    pub material: Option<usize>,
    /// The node's world transform.
    pub world: Mat4,
}

/// A `KHR_lights_punctual` light, placed in the world.
#[derive(Debug, Clone, PartialEq)]
pub enum ModelLight {
    Directional {
        direction: Vec3,
        color: [f32; 3],
        intensity: f32,
    },
    Point {
        position: Vec3,
        color: [f32; 3],
        intensity: f32,
        range: Option<f32>,
    },
    Spot {
        position: Vec3,
        direction: Vec3,
        color: [f32; 3],
        intensity: f32,
        range: Option<f32>,
        outer_cone_deg: f32,
    },
}

/// A perspective glTF camera, placed in the world.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelCamera {
    pub name: String,
    pub eye: Vec3,
    pub forward: Vec3,
    pub fov_y_deg: f32,
    pub near: f32,
    pub far: f32,
}

/// Everything toonbox takes from one glTF file.
#[derive(Debug, Clone, Default)]
pub struct GltfModel {
    /// Meshes by part key (`meshes[i].primitives[j]`).
    pub meshes: BTreeMap<String, MeshData>,
    /// Decoded textures by part key (`images[k]`, or `materials[m].baseColorTexture` for a texture
    /// with its material's factor multiplied in).
    pub images: BTreeMap<String, Arc<Image>>,
    pub materials: Vec<ModelMaterial>,
    pub instances: Vec<Instance>,
    pub lights: Vec<ModelLight>,
    pub cameras: Vec<ModelCamera>,
    /// The meshes (part keys) with UVs but no tangents in the file: `mesh_for` makes MikkTSpace
    /// tangents for them when a normal map needs them.
    pub tangents_wanted: std::collections::BTreeSet<String>,
    /// The orthographic cameras' names: skipped (toonbox's cameras are perspective), kept so that
    /// `--camera NAME` can say why there is no such camera.
    pub skipped_cameras: Vec<String>,
    /// Whether the file is VRM (0.x or 1.0).
    pub vrm: bool,
    /// What was skipped or approximated, each naming its JSON path.
    pub warnings: Vec<String>,
}

impl GltfModel {
    /// Mesh `key`, with MikkTSpace tangents made when `normal_mapped` and the file gave none.
    pub fn mesh_for(&self, key: &str, normal_mapped: bool) -> Option<MeshData> {
        let mesh = self.meshes.get(key)?;
        if normal_mapped && self.tangents_wanted.contains(key) {
            Some(primitive::with_tangents(mesh))
        } else {
            Some(mesh.clone())
        }
    }
}

/// How a scene names part `json_path` of the model `file`: `file#json_path`.
pub fn part_key(file: &str, json_path: &str) -> String {
    format!("{file}#{json_path}")
}

/// A primitive's part key within its model: `meshes[i].primitives[j]`.
fn primitive_key(mesh: &gltf::Mesh, primitive: &gltf::Primitive) -> String {
    format!("meshes[{}].primitives[{}]", mesh.index(), primitive.index())
}

/// The model file and the part of a part key, when `name` is one (`x.glb#meshes[0]...`).
pub fn split_part_key(name: &str) -> Option<(&str, &str)> {
    // A part's JSON path never holds `#`; a file name may (`x#y.gltf`).
    let (file, part) = name.rsplit_once('#')?;
    let ext = file.rsplit_once('.')?.1.to_ascii_lowercase();
    matches!(ext.as_str(), "gltf" | "glb" | "vrm").then_some((file, part))
}

/// Extensions toonbox reads (the rest are named in a warning, or refused when required).
const SUPPORTED_EXTENSIONS: [&str; 4] = [
    "KHR_lights_punctual",
    "VRM",
    "VRMC_vrm",
    "VRMC_materials_mtoon",
];

/// The files beside the model that a glTF, GLB or VRM file's `bytes` name (buffers' and images'
/// URIs that are not `data:`), percent-decoded, without reading them.
pub fn referenced_files(bytes: &[u8]) -> Result<Vec<String>, GltfError> {
    let gltf = resources::parse(bytes)?;
    let buffers = gltf.document.buffers().filter_map(|b| match b.source() {
        gltf::buffer::Source::Uri(uri) => Some((format!("buffers[{}].uri", b.index()), uri)),
        gltf::buffer::Source::Bin => None,
    });
    let images = gltf.document.images().filter_map(|i| match i.source() {
        gltf::image::Source::Uri { uri, .. } => Some((format!("images[{}].uri", i.index()), uri)),
        gltf::image::Source::View { .. } => None,
    });
    let mut files = Vec::new();
    for (path, uri) in buffers.chain(images) {
        if let Some(file) = resources::beside(uri).map_err(|e| GltfError::at(path, e))? {
            files.push(file);
        }
    }
    Ok(files)
}

/// Reads a glTF, GLB or VRM file's `bytes`; `read_beside` reads a file its URIs name (relative to
/// the model's folder, already percent-decoded).
pub fn load(
    bytes: &[u8],
    read_beside: &dyn Fn(&str) -> Result<Vec<u8>, String>,
) -> Result<GltfModel, GltfError> {
    load_within(bytes, read_beside, &mut SceneImages::default())
}

/// Like [`load`], its images decoded through a scene's `decoded` images (once per content, within
/// the scene's one budget).
pub fn load_within(
    bytes: &[u8],
    read_beside: &dyn Fn(&str) -> Result<Vec<u8>, String>,
    decoded: &mut SceneImages,
) -> Result<GltfModel, GltfError> {
    let mut model = GltfModel::default();
    let gltf = resources::parse(bytes)?;
    let document = &gltf.document;

    if let Some(required) = document
        .extensions_required()
        .find(|e| !SUPPORTED_EXTENSIONS.contains(e))
    {
        return Err(GltfError::at(
            "extensionsRequired",
            format!(
                "the model requires the extension `{required}`, which toonbox does not support \
                 (it reads {})",
                SUPPORTED_EXTENSIONS.join(", ")
            ),
        ));
    }
    let unsupported: Vec<&str> = document
        .extensions_used()
        .filter(|e| !SUPPORTED_EXTENSIONS.contains(e))
        .collect();
    if !unsupported.is_empty() {
        model.warnings.push(format!(
            "extensionsUsed: ignoring the extensions {} (the model may look different)",
            unsupported.join(", ")
        ));
    }
    model.vrm = document
        .extensions_used()
        .any(|e| e == "VRM" || e == "VRMC_vrm");

    let buffers = resources::buffers(document, gltf.blob.as_deref(), read_beside)?;
    checks::accessors(document, &buffers)?;
    // Each accessor is within its cap and its buffer; now the model's totals, before any read.
    values::check_counts(document)?;

    let vrm0 = mtoon::vrm0_materials(document);
    for material in document.materials() {
        let m = material_of(
            document,
            &material,
            &vrm0,
            Sources {
                buffers: &buffers,
                read_beside,
                decoded: &mut *decoded,
            },
            &mut model,
        );
        model.materials.push(m);
    }

    let mut triangles = 0usize;
    for mesh in document.meshes() {
        for primitive in mesh.primitives() {
            let key = primitive_key(&mesh, &primitive);
            match primitive::read(&primitive, &key, &buffers)? {
                primitive::Read::Mesh(data, tangents_wanted, notes) => {
                    if tangents_wanted {
                        model.tangents_wanted.insert(key.clone());
                    }
                    triangles += data.indices.len() / 3;
                    if triangles > MAX_TRIANGLES {
                        return Err(GltfError::at(
                            key,
                            format!("the model has over {MAX_TRIANGLES} triangles"),
                        ));
                    }
                    model.warnings.extend(notes);
                    model.meshes.insert(key, data);
                }
                primitive::Read::Skipped(why) => model.warnings.push(why),
            }
        }
    }
    place_nodes(document, &mut model)?;

    let animated = document.skins().len() > 0
        || document.animations().len() > 0
        || document
            .meshes()
            .flat_map(|m| m.primitives())
            .any(|p| p.morph_targets().len() > 0);
    if model.instances.is_empty() {
        model.warnings.push(format!(
            "the file places no triangle mesh ({} mesh(es), {} read): nothing of it is drawn",
            document.meshes().len(),
            model.meshes.len()
        ));
    }
    if animated {
        model.warnings.push(
            "skins, morph targets and animations are not played: the model shows in its bind pose"
                .into(),
        );
    }
    Ok(model)
}

/// Where a material's images come from: the file's buffers, the files beside it, and the scene's
/// decoded images (once per content, within one budget).
struct Sources<'a, 'b> {
    buffers: &'a [std::borrow::Cow<'b, [u8]>],
    read_beside: &'a dyn Fn(&str) -> Result<Vec<u8>, String>,
    decoded: &'a mut SceneImages,
}

/// A material's colours and textures (decoding the images it uses).
fn material_of(
    document: &gltf::Document,
    material: &gltf::Material,
    vrm0: &BTreeMap<usize, MToon>,
    sources: Sources,
    model: &mut GltfModel,
) -> ModelMaterial {
    let index = material.index().unwrap_or(0);
    let path = format!("materials[{index}]");
    let Sources {
        buffers,
        read_beside,
        decoded,
    } = sources;
    let pbr = material.pbr_metallic_roughness();
    let base_color = pbr.base_color_factor();
    let mut texture_of = |info_index: usize, tex_coord: u32, what: &str| -> String {
        if tex_coord != 0 {
            model.warnings.push(format!(
                "{path}.{what}: uses TEXCOORD_{tex_coord}; toonbox reads TEXCOORD_0"
            ));
        }
        let key = format!("images[{info_index}]");
        if !model.images.contains_key(&key) {
            let image = resources::image(document, buffers, read_beside, info_index, decoded)
                .unwrap_or_else(|e| {
                    model
                        .warnings
                        .push(format!("{e} (showing a checker instead)"));
                    Arc::new(Image::checker())
                });
            model.images.insert(key.clone(), image);
        }
        key
    };
    let base_texture = pbr.base_color_texture().map(|info| {
        let source = info.texture().source().index();
        texture_of(
            source,
            info.tex_coord(),
            "pbrMetallicRoughness.baseColorTexture",
        )
    });
    let normal_texture = material.normal_texture().map(|info| {
        let source = info.texture().source().index();
        texture_of(source, info.tex_coord(), "normalTexture")
    });
    let mtoon = mtoon::vrm1_material(material)
        .or_else(|| vrm0.get(&index).cloned())
        .map(|m| m.with_lit(base_color));
    let matcap_index = (mtoon.as_ref()).and_then(|m| m.matcap_texture);
    let matcap_source =
        matcap_index.map(|i| document.textures().nth(i).map(|t| t.source().index()));
    let matcap_texture = matcap_source
        .flatten()
        .map(|source| texture_of(source, 0, "MToon matcap"));
    if let (Some(i), Some(None)) = (matcap_index, matcap_source) {
        model.warnings.push(format!(
            "{path}: the MToon MatCap names texture {i}, which the file does not have; no MatCap"
        ));
    }
    // A texture under a non-white factor: bake the product (textures are sRGB, the factor linear).
    let base_color_texture = base_texture.map(|key| {
        if base_color[..3].iter().all(|c| (c - 1.0).abs() < 1e-4) {
            return key;
        }
        let baked = format!("{path}.baseColorTexture");
        if let Some(image) = model.images.get(&key) {
            // The tinted copy is a decoded image of its own: it counts against the budget.
            let bytes = image.rgba.len() as u64;
            if let Err(why) = decoded.hold(&baked, bytes) {
                model.warnings.push(format!(
                    "{baked}: the texture tinted by baseColorFactor is not made ({why}); the \
                     untinted texture is used"
                ));
                return key;
            }
            let mut tinted = Image::clone(image);
            for px in tinted.rgba.chunks_exact_mut(4) {
                for c in 0..3 {
                    let linear = crate::color::srgb_to_linear(px[c] as f32 / 255.0) * base_color[c];
                    px[c] = (crate::color::linear_to_srgb(linear) * 255.0).round() as u8;
                }
            }
            model.images.insert(baked.clone(), Arc::new(tinted));
        }
        baked
    });
    ModelMaterial {
        name: material
            .name()
            .map(str::to_string)
            .unwrap_or_else(|| format!("material {index}")),
        base_color,
        base_color_texture,
        normal_texture,
        mtoon,
        matcap_texture,
    }
}

/// Walks the default scene's node tree (or every root node when the file has no scene), placing
/// each mesh primitive, light and camera with its node's world transform.
fn place_nodes(document: &gltf::Document, model: &mut GltfModel) -> Result<(), GltfError> {
    let roots: Vec<gltf::Node> = match document
        .default_scene()
        .or_else(|| document.scenes().next())
    {
        Some(scene) => scene.nodes().collect(),
        None => {
            let children: std::collections::BTreeSet<usize> = document
                .nodes()
                .flat_map(|n| n.children().map(|c| c.index()).collect::<Vec<_>>())
                .collect();
            document
                .nodes()
                .filter(|n| !children.contains(&n.index()))
                .collect()
        }
    };
    let mut visited = vec![false; document.nodes().len()];
    let mut placed_triangles = 0usize;
    let mut stack: Vec<(gltf::Node, Mat4)> = roots
        .into_iter()
        .rev()
        .map(|n| (n, Mat4::IDENTITY))
        .collect();
    while let Some((node, parent)) = stack.pop() {
        let path = format!("nodes[{}]", node.index());
        if std::mem::replace(&mut visited[node.index()], true) {
            return Err(GltfError::at(
                path,
                "the node is reached twice: the node hierarchy must be a tree",
            ));
        }
        let local = Mat4::from_cols_array_2d(&node.transform().matrix());
        let world = parent * local;
        if !world.is_finite() {
            return Err(GltfError::at(path, "the transform is not finite"));
        }
        for (axis, x) in ["x", "y", "z"].iter().zip(world.w_axis.to_array()) {
            values::coordinate(&path, &format!("translation (world {axis})"), x)?;
        }
        let name = node
            .name()
            .map(str::to_string)
            .unwrap_or_else(|| format!("node {}", node.index()));
        if let Some(mesh) = node.mesh() {
            if has_shear(world) {
                model.warnings.push(format!(
                    "{path}: its world transform shears (a non-uniform scale under a rotation), which \
                     an object's position, rotation and scale cannot hold: the part is placed \
                     approximately"
                ));
            }
            for primitive in mesh.primitives() {
                let key = primitive_key(&mesh, &primitive);
                if !model.meshes.contains_key(&key) {
                    continue;
                }
                if model.instances.len() >= MAX_INSTANCES {
                    return Err(GltfError::at(
                        path,
                        format!("the model places over {MAX_INSTANCES} meshes"),
                    ));
                }
                let suffix = if mesh.primitives().len() > 1 {
                    format!(" ({})", primitive.index())
                } else {
                    String::new()
                };
                placed_triangles += model.meshes[&key].indices.len() / 3;
                if placed_triangles > MAX_PLACED_TRIANGLES {
                    return Err(GltfError::at(
                        path,
                        format!(
                            "the placed meshes draw over {MAX_PLACED_TRIANGLES} triangles in all \
                             (instances × their triangles)"
                        ),
                    ));
                }
                model.instances.push(Instance {
                    name: format!("{name}{suffix}"),
                    mesh: key,
                    material: primitive.material().index(),
                    world,
                });
            }
        }
        if let Some(camera) = node.camera() {
            place_camera(&camera, &name, world, &path, model)?;
        }
        if let Some(light) = node.light() {
            place_light(&light, world, model)?;
        }
        for child in node.children() {
            stack.push((child, world));
        }
    }
    Ok(())
}

/// Whether `world` is not a translation × rotation × scale (what a scene object can hold).
fn has_shear(world: Mat4) -> bool {
    let (scale, rotation, translation) = world.to_scale_rotation_translation();
    let again = Mat4::from_scale_rotation_translation(scale, rotation, translation);
    let size = scale.abs().max_element().max(1e-6);
    (0..3).any(|c| (world.col(c) - again.col(c)).truncate().length() > 1e-3 * size)
}

fn place_camera(
    camera: &gltf::Camera,
    name: &str,
    world: Mat4,
    path: &str,
    model: &mut GltfModel,
) -> Result<(), GltfError> {
    let camera_path = format!("cameras[{}]", camera.index());
    let name = camera.name().unwrap_or(name).to_string();
    match camera.projection() {
        gltf::camera::Projection::Perspective(p) => {
            let (yfov, near, far) = values::perspective(&camera_path, &p)?;
            let (_, rotation, eye) = world.to_scale_rotation_translation();
            let near = near.max(1e-4);
            model.cameras.push(ModelCamera {
                name,
                eye,
                forward: (rotation * Vec3::NEG_Z).normalize_or(Vec3::NEG_Z),
                fov_y_deg: yfov.to_degrees().clamp(1.0, 170.0),
                near,
                far: far.unwrap_or(near * 10_000.0).max(near * 2.0),
            });
        }
        gltf::camera::Projection::Orthographic(_) => {
            model.warnings.push(format!(
                "{path}: the orthographic camera `{}` is skipped (toonbox's cameras are perspective)",
                crate::text::shown(&name)
            ));
            model.skipped_cameras.push(name);
        }
    }
    Ok(())
}

fn place_light(
    light: &gltf::khr_lights_punctual::Light,
    world: Mat4,
    model: &mut GltfModel,
) -> Result<(), GltfError> {
    use gltf::khr_lights_punctual::Kind;
    values::light(
        &format!("extensions.KHR_lights_punctual.lights[{}]", light.index()),
        light,
    )?;
    let (_, rotation, position): (Vec3, Quat, Vec3) = world.to_scale_rotation_translation();
    let direction = (rotation * Vec3::NEG_Z).normalize_or(Vec3::NEG_Y);
    let color = light.color();
    let intensity = light.intensity();
    model.lights.push(match light.kind() {
        Kind::Directional => ModelLight::Directional {
            direction,
            color,
            intensity,
        },
        Kind::Point => ModelLight::Point {
            position,
            color,
            intensity,
            range: light.range(),
        },
        Kind::Spot {
            outer_cone_angle, ..
        } => ModelLight::Spot {
            position,
            direction,
            color,
            intensity,
            range: light.range(),
            outer_cone_deg: outer_cone_angle.to_degrees(),
        },
    });
    Ok(())
}
