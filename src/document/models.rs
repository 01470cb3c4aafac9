//! Bringing one's own model into a document: adding a model file to a project's scene (the file
//! and every file it names copied into `assets/meshes/`, so the project stays self-contained; never
//! over a file already there), removing and duplicating objects, and saving a scene opened from a
//! model as a project of its own (the `init` layout, the model, the scene).

use std::collections::BTreeSet;
use std::path::{Component, Path, PathBuf};

use super::Document;
use super::model_scene::{ModelParts, UniqueNames, model_parts as model_parts_of};
use super::source::{model_look, model_object};
use crate::changes::Changes;
use crate::scene::model::{ModelFormat, unknown_format};
use crate::scene::{Albedo, Object, assets, gltf, obj};

/// Where added models go in a project.
pub const MODELS_DIR: &str = "assets/meshes";

/// `name` relative to the model's folder, refused when it leaves it (absolute, or `..`).
fn inside(name: &str) -> Result<PathBuf, String> {
    let path = Path::new(name);
    if path
        .components()
        .any(|c| !matches!(c, Component::Normal(_) | Component::CurDir))
    {
        return Err(format!(
            "`{name}` is outside the model's folder: copy the model and its files into one folder first"
        ));
    }
    Ok(path.to_path_buf())
}

/// The folder of file `path` as a project (its path guard) and the file's name in it.
fn folder_of(path: &Path) -> Result<(crate::project::Project, String), String> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .ok_or_else(|| format!("{}: not a file", path.display()))?;
    Ok((crate::project::Project::at(dir), name))
}

/// The file `path` and, for a model, the files it names beside itself (buffers, images, MTL
/// libraries, textures): each as its path relative to `path`'s folder and its bytes, read once
/// through the folder's path guard. A name that leaves the folder is refused.
fn model_files(path: &Path) -> Result<Vec<(PathBuf, Vec<u8>)>, String> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let (project, name) = folder_of(path)?;
    let read = |file: &str| {
        project
            .read(file)
            .map_err(|e| format!("{file}: {}", e.reason()))
    };
    let bytes = read(&name)?;
    let named: Vec<String> = match ModelFormat::of(path) {
        Some(ModelFormat::Gltf | ModelFormat::Vrm) => {
            gltf::referenced_files(&bytes).map_err(|e| format!("{name}: {e}"))?
        }
        Some(ModelFormat::Obj) => {
            let loaded = assets::load_obj_materials(&project, &name).map_err(|d| d.message)?;
            let text = String::from_utf8_lossy(&bytes);
            let libraries = (text.lines())
                .filter_map(|line| line.trim().strip_prefix("mtllib "))
                .map(|lib| lib.trim().to_string());
            let textures = (loaded.materials.iter()).filter_map(|m| m.diffuse_texture.clone());
            libraries.chain(textures).collect()
        }
        // Not a model (a texture): the file alone.
        None => Vec::new(),
    };
    let mut out = vec![(PathBuf::from(&name), bytes)];
    for file in named {
        let rel = inside(&file)?;
        if out.iter().any(|(p, _)| *p == rel) || !dir.join(&rel).is_file() {
            continue;
        }
        let bytes = read(&file)?;
        out.push((rel, bytes));
    }
    Ok(out)
}

/// Writes `files` (relative paths and bytes) under `to`, atomically file by file.
fn write_files(files: &[(PathBuf, Vec<u8>)], to: &Path) -> Result<(), String> {
    for (rel, bytes) in files {
        crate::files::write_atomically(&to.join(rel), bytes).map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// A new folder under `root/MODELS_DIR` for model `path` (named after the model; `-2`, `-3`… when
/// taken), as a project path.
fn new_model_folder(path: &Path, root: &Path) -> String {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().replace(['/', '\\', '#'], "_"))
        .unwrap_or_else(|| "model".into());
    let base = root.join(MODELS_DIR);
    let mut folder = stem.clone();
    let mut n = 2;
    while base.join(&folder).exists() {
        folder = format!("{stem}-{n}");
        n += 1;
    }
    format!("{MODELS_DIR}/{folder}")
}

/// The objects, materials and ramps that model `path` adds to a scene, read where it is (so a
/// model that does not load is refused before anything is copied), naming its parts by `rel`, the
/// project path it will have.
fn model_parts(path: &Path, rel: &str) -> Result<ModelParts, String> {
    let (project, name) = folder_of(path)?;
    match ModelFormat::of(path) {
        Some(ModelFormat::Gltf | ModelFormat::Vrm) => {
            let model = assets::load_model(&project, &name)
                .map_err(|d| format!("{}: {}", path.display(), d.message))?;
            // glTF's default material is white.
            let (_, materials) = model_look([1.0; 3]);
            Ok(model_parts_of(rel, &model, &materials["model"]))
        }
        Some(ModelFormat::Obj) => {
            let loaded = assets::load_mesh(&project, &name, false)
                .map_err(|d| format!("{}: {}", path.display(), d.message))?;
            let (ramps, materials) = model_look(loaded.diffuse.unwrap_or([0.95, 0.62, 0.35]));
            let stem = Path::new(rel)
                .file_stem()
                .map_or("model".into(), |s| s.to_string_lossy().to_string());
            let objects = vec![Object {
                name: stem,
                mesh: rel.to_string(),
                ..model_object()
            }];
            Ok(ModelParts {
                ramps,
                materials,
                objects,
            })
        }
        None => Err(unknown_format(path)),
    }
}

impl Document {
    /// Whether models added to this document are copied into its project: it was opened from a
    /// scene file inside a project folder (not the built-in scene, not a model).
    pub fn can_add_models(&self) -> bool {
        self.scene_file().is_some() && self.project().root().is_some()
    }

    /// Copies model `path` (OBJ, glTF, GLB, VRM) and the files it names into the project's
    /// `assets/meshes/` and adds its objects (with their materials and ramps, renamed where the
    /// scene has the name already); returns the new objects' names.
    pub fn add_model(&mut self, path: &Path) -> Result<Vec<String>, String> {
        let root = match (self.can_add_models(), self.project().root()) {
            (true, Some(root)) => root.to_path_buf(),
            _ => {
                return Err("models are added to a project's scene: open or save one first".into());
            }
        };
        let folder = new_model_folder(path, &root);
        let (_, name) = folder_of(path)?;
        let rel = format!("{folder}/{name}");
        let parts = model_parts(path, &rel)?;
        write_files(&model_files(path)?, &root.join(&folder))?;
        let mut added = Vec::new();
        self.edit(
            Changes {
                assets: true,
                objects: true,
                ramps: true,
                ..Default::default()
            },
            |scene| {
                let mut ramp_names = UniqueNames::with_taken(scene.ramps.keys().cloned());
                let mut ramp_renamed = std::collections::BTreeMap::new();
                for (name, ramp) in parts.ramps {
                    let new = if scene.ramps.get(&name) == Some(&ramp) {
                        name.clone()
                    } else {
                        ramp_names.take(&name)
                    };
                    ramp_renamed.insert(name, new.clone());
                    scene.ramps.insert(new, ramp);
                }
                let rename_ramp = |r: &String| ramp_renamed.get(r).cloned().unwrap_or(r.clone());
                let mut material_names = UniqueNames::with_taken(scene.materials.keys().cloned());
                let mut material_renamed = std::collections::BTreeMap::new();
                for (name, mut material) in parts.materials {
                    material.ramp = rename_ramp(&material.ramp);
                    material.specular_ramp = material.specular_ramp.as_ref().map(rename_ramp);
                    let new = material_names.take(&name);
                    material_renamed.insert(name, new.clone());
                    scene.materials.insert(new, material);
                }
                let mut object_names =
                    UniqueNames::with_taken(scene.objects.iter().map(|o| o.name.clone()));
                for mut object in parts.objects {
                    object.name = object_names.take(&object.name);
                    object.material = material_renamed
                        .get(&object.material)
                        .cloned()
                        .unwrap_or(object.material);
                    added.push(object.name.clone());
                    scene.objects.push(object);
                }
                true
            },
        );
        Ok(added)
    }

    /// Removes object `index`; false when there is none.
    pub fn remove_object(&mut self, index: usize) -> bool {
        self.edit(objects_changed(), |scene| {
            (index < scene.objects.len())
                .then(|| scene.objects.remove(index))
                .is_some()
        })
    }

    /// Adds a copy of object `index` (named `NAME 2`, …, placed beside it); returns its index.
    pub fn duplicate_object(&mut self, index: usize) -> Option<usize> {
        let mut at = None;
        self.edit(objects_changed(), |scene| {
            let Some(original) = scene.objects.get(index).cloned() else {
                return false;
            };
            let mut names = UniqueNames::with_taken(scene.objects.iter().map(|o| o.name.clone()));
            let size = self_size(&original);
            scene.objects.insert(
                index + 1,
                Object {
                    name: names.take(&original.name),
                    position: original.position + glam::Vec3::X * size,
                    ..original
                },
            );
            at = Some(index + 1);
            true
        });
        at
    }

    /// Writes this scene (opened from a model) as a new project in `dir`: the `init` layout, the
    /// model's meshes and textures under `assets/meshes/NAME/`, and `scenes/NAME.ron`; returns the
    /// scene file. `dir` must not hold files already.
    pub fn save_as_project(
        &self,
        dir: &Path,
        camera: Option<&crate::scene::Camera>,
    ) -> Result<PathBuf, String> {
        if std::fs::read_dir(dir).is_ok_and(|mut d| d.next().is_some()) {
            return Err(format!(
                "{}: is not empty; a new project needs an empty folder",
                dir.display()
            ));
        }
        let root = self
            .project()
            .root()
            .map(Path::to_path_buf)
            .ok_or("the built-in scene has no files to save: `toonbox init DIR` writes it")?;
        crate::document::scaffold::init(dir, false).map_err(|e| e.to_string())?;
        let name = (self.scene().objects.first())
            .and_then(|o| o.mesh.split('#').next())
            .and_then(|m| Path::new(m).file_stem())
            .map_or("model".to_string(), |s| s.to_string_lossy().to_string());
        let folder = format!("{MODELS_DIR}/{name}");
        let mut scene = self.to_save(camera);
        let mut copied = BTreeSet::new();
        let mut written = BTreeSet::new();
        let mut relocate = |path: &str| -> Result<String, String> {
            let (file, part) = match gltf::split_part_key(path) {
                Some((file, part)) => (file, Some(part)),
                None => (path, None),
            };
            let moved = format!("{folder}/{file}");
            if root.join(inside(file)?).is_file() {
                // The file, and for a model the files it names, each copied once.
                let from = root.join(file);
                let to = dir.join(&moved);
                let (from_dir, to_dir) =
                    (from.parent().unwrap_or(&root), to.parent().unwrap_or(dir));
                let files: Vec<_> = model_files(&from)?
                    .into_iter()
                    .filter(|(rel, _)| copied.insert(from_dir.join(rel)))
                    .collect();
                write_files(&files, to_dir)?;
                return Ok(match part {
                    Some(part) => gltf::part_key(&moved, part),
                    None => moved,
                });
            }
            // A mesh with no file of its own (one of an OBJ's material groups): written out as OBJ.
            let mesh = self
                .assets()
                .meshes
                .get(path)
                .ok_or_else(|| format!("{path}: neither a file nor a loaded mesh"))?;
            let file = format!("{folder}/{}.obj", path.replace(['#', '/', '\\', ' '], "_"));
            if written.insert(file.clone()) {
                crate::files::write_atomically(&dir.join(&file), obj::to_obj_text(mesh).as_bytes())
                    .map_err(|e| e.to_string())?;
            }
            Ok(file)
        };
        for object in &mut scene.objects {
            object.mesh = relocate(&object.mesh)?;
        }
        for material in scene.materials.values_mut() {
            if let Albedo::Texture(t) = &material.albedo {
                material.albedo = Albedo::Texture(relocate(t)?);
            }
            if let Some(n) = &material.normal_map {
                material.normal_map = Some(relocate(n)?);
            }
            if let Some(matcap) = &mut material.matcap {
                matcap.texture = relocate(&matcap.texture)?;
                if let Some(mask) = &matcap.mask {
                    matcap.mask = Some(relocate(mask)?);
                }
            }
        }
        let file = dir.join(format!("scenes/{name}.ron"));
        crate::files::write_atomically(&file, scene.to_ron().as_bytes())
            .map_err(|e| e.to_string())?;
        Ok(file)
    }
}

fn objects_changed() -> Changes {
    Changes {
        objects: true,
        ..Default::default()
    }
}

/// A step the size of an object's scale, for placing a duplicate beside it.
fn self_size(object: &Object) -> f32 {
    object.scale.max_element().max(0.1) * 1.5
}
