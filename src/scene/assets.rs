//! Loading what a scene refers to — meshes, textures, sky faces, ramps — with placeholders.
//!
//! Nothing a scene names can stop it from loading: a missing or broken mesh becomes a unit cube, a
//! missing or broken texture a magenta checker, and each such substitution is reported as a warning
//! naming the path and the reason. Paths outside the project are refused by `Project`.

use std::collections::BTreeMap;
use std::sync::Arc;

use super::decoded::SceneImages;
use super::gltf::{self, GltfModel};
pub use super::image::{Image, ImageBudget, cube_faces_from_equirect};
use super::mesh::{MeshData, MeshError, MeshOptions};
use super::obj::{self, LoadedObj};
use super::ramp::RAMP_WIDTH;
use super::{Scene, Sky};
use crate::diagnostic::{Diagnostic, Severity};
use crate::project::{AssetError, Project};

/// Everything a scene needs on the CPU side, ready for upload.
#[derive(Debug, Clone, Default)]
pub struct SceneAssets {
    /// Meshes by the path the scene names them with.
    pub meshes: BTreeMap<String, MeshData>,
    /// Images by path (albedo textures are sRGB, normal maps linear: the renderer decides); paths
    /// naming the same content share one decoded image (the renderer uploads it once).
    pub images: BTreeMap<String, Arc<Image>>,
    /// Six square faces, or none when the scene has no sky; faces of one content share one image.
    pub sky: Option<[Arc<Image>; 6]>,
    /// The ramp atlas: `RAMP_WIDTH`-texel rows, each ramp's rows together, in the order of
    /// `ramp_rows`.
    pub ramp_atlas: Vec<[u8; 4]>,
    /// The ramp each atlas row belongs to (a 2D ramp's name once per row).
    pub ramp_rows: Vec<String>,
    /// What was substituted or switched off, and why (each naming its file, and line if known).
    pub warnings: Vec<Diagnostic>,
}

impl SceneAssets {
    /// The atlas row where ramp `name` starts.
    pub fn ramp_row(&self, name: &str) -> u32 {
        self.ramp_rows.iter().position(|r| r == name).unwrap_or(0) as u32
    }

    /// How many atlas rows ramp `name` has (1 for a 1D ramp).
    pub fn ramp_row_count(&self, name: &str) -> u32 {
        self.ramp_rows.iter().filter(|r| *r == name).count().max(1) as u32
    }

    /// Each ramp's baked rows, by name (what the ramp painter shows).
    pub fn baked_ramps(&self) -> BTreeMap<String, Vec<Vec<[u8; 4]>>> {
        let mut out: BTreeMap<String, Vec<Vec<[u8; 4]>>> = BTreeMap::new();
        for (name, row) in self
            .ramp_rows
            .iter()
            .zip(self.ramp_atlas.chunks(RAMP_WIDTH as usize))
        {
            out.entry(name.clone()).or_default().push(row.to_vec());
        }
        out
    }

    /// Bakes the scene's ramps into the atlas (again, after their stops were edited): each ramp's
    /// rows in name order (from its stops, or from its image), or one white row when the scene
    /// has none.
    pub fn bake_ramps(&mut self, scene: &Scene) {
        self.ramp_rows.clear();
        self.ramp_atlas.clear();
        for (name, ramp) in &scene.ramps {
            let from_image = ramp.image.as_ref().and_then(|p| self.images.get(p));
            let mut rows = from_image.map_or_else(|| ramp.bake_rows(), |image| image_rows(image));
            rows.truncate(super::ramp::MAX_RAMP_ROWS);
            for row in rows {
                self.ramp_rows.push(name.clone());
                self.ramp_atlas.extend(row);
            }
        }
        if self.ramp_atlas.is_empty() {
            self.ramp_rows.push(String::new());
            self.ramp_atlas
                .extend(std::iter::repeat_n([255u8; 4], RAMP_WIDTH as usize));
        }
    }
}

/// A ramp image's rows, resampled (nearest) to `RAMP_WIDTH` texels and at most `MAX_RAMP_ROWS`
/// rows; its bytes are the ramp's linear values, as a baked row's are.
fn image_rows(image: &Image) -> Vec<Vec<[u8; 4]>> {
    let rows = (image.height as usize).clamp(1, super::ramp::MAX_RAMP_ROWS);
    (0..rows)
        .map(|k| {
            let y = k * image.height as usize / rows;
            (0..RAMP_WIDTH as usize)
                .map(|i| {
                    let x = i * image.width as usize / RAMP_WIDTH as usize;
                    let at = (y * image.width as usize + x) * 4;
                    let p = image.rgba.get(at..at + 4).unwrap_or(&[255; 4]);
                    [p[0], p[1], p[2], 255]
                })
                .collect()
        })
        .collect()
}

/// The placeholder mesh: a unit cube.
pub fn unit_cube() -> MeshData {
    const CUBE: &str = "v -0.5 -0.5 -0.5\nv 0.5 -0.5 -0.5\nv 0.5 0.5 -0.5\nv -0.5 0.5 -0.5\n\
        v -0.5 -0.5 0.5\nv 0.5 -0.5 0.5\nv 0.5 0.5 0.5\nv -0.5 0.5 0.5\n\
        vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n\
        f 5/1 6/2 7/3 8/4\nf 2/1 1/2 4/3 3/4\nf 6/1 2/2 3/3 7/4\nf 1/1 5/2 8/3 4/4\nf 8/1 7/2 3/3 4/4\nf 1/1 2/2 6/3 5/4\n";
    obj::load_obj(CUBE, "<unit cube>", MeshOptions::default(), |_| {
        Err(String::new())
    })
    .map(|l| l.mesh)
    .unwrap_or_default()
}

/// Loads one OBJ through the project (MTL libraries resolve beside it, inside the project), with
/// MikkTSpace tangents when `tangents` (a normal map will use the mesh).
pub fn load_mesh(project: &Project, path: &str, tangents: bool) -> Result<LoadedObj, Diagnostic> {
    let options = MeshOptions {
        tangents,
        ..Default::default()
    };
    read_obj(project, path, |text, read_mtl| {
        obj::load_obj(text, path, options, read_mtl)
    })
}

/// One OBJ's MTL materials through the project, as `load_mesh` reads them, without its geometry.
pub fn load_obj_materials(project: &Project, path: &str) -> Result<LoadedObj, Diagnostic> {
    read_obj(project, path, |text, read_mtl| {
        obj::obj_materials(text, path, read_mtl)
    })
}

/// Reads OBJ `path` through the project and hands its text and an MTL reader (libraries resolve
/// beside it, inside the project) to `parse`; errors name the file and line.
fn read_obj(
    project: &Project,
    path: &str,
    parse: impl FnOnce(&str, &dyn Fn(&str) -> Result<String, String>) -> Result<LoadedObj, MeshError>,
) -> Result<LoadedObj, Diagnostic> {
    let bytes = project
        .read(path)
        .map_err(|e| Diagnostic::file(path, Severity::Error, e.reason(), vec![]))?;
    let text = String::from_utf8_lossy(&bytes);
    let dir = std::path::Path::new(path)
        .parent()
        .map(|p| p.to_string_lossy().to_string())
        .unwrap_or_default();
    let read_mtl = |mtl: &str| {
        let joined = if dir.is_empty() {
            mtl.to_string()
        } else {
            format!("{dir}/{mtl}")
        };
        let bytes = project
            .read(&joined)
            .map_err(|e: AssetError| e.to_string())?;
        String::from_utf8(bytes).map_err(|_| "not UTF-8 text".to_string())
    };
    parse(&text, &read_mtl).map_err(|e| match e {
        MeshError::AtLine { line, message, .. } => {
            Diagnostic::at_line(path, &text, line as u32, 1, Severity::Error, message)
        }
        MeshError::File { message, .. } => Diagnostic::file(path, Severity::Error, message, vec![]),
    })
}

/// Reads a glTF, GLB or VRM model through the project: the files its URIs name resolve beside it,
/// inside the project (the path guard applies to them as to the model).
pub fn load_model(project: &Project, path: &str) -> Result<GltfModel, Diagnostic> {
    load_model_within(project, path, &mut SceneImages::default())
}

/// Like [`load_model`], its images decoded through a scene load's `images`.
fn load_model_within(
    project: &Project,
    path: &str,
    images: &mut SceneImages,
) -> Result<GltfModel, Diagnostic> {
    let bytes = project
        .read(path)
        .map_err(|e| Diagnostic::file(path, Severity::Error, e.reason(), vec![]))?;
    let dir = std::path::Path::new(path)
        .parent()
        .map(|p| p.to_string_lossy().to_string())
        .unwrap_or_default();
    let read_beside = |name: &str| {
        let joined = if dir.is_empty() {
            name.to_string()
        } else {
            format!("{dir}/{name}")
        };
        project.read(&joined).map_err(|e: AssetError| e.to_string())
    };
    gltf::load_within(&bytes, &read_beside, images)
        .map_err(|e| Diagnostic::file(path, Severity::Error, e.to_string(), vec![]))
}

/// What one load reads once: the glTF models a scene's part keys
/// (`file.glb#meshes[0].primitives[0]`) name (a model that failed to load is remembered with its
/// error), and every decoded image, once per content, under the scene's one budget.
#[derive(Default)]
struct Models {
    models: BTreeMap<String, Result<std::rc::Rc<GltfModel>, Diagnostic>>,
    images: SceneImages,
}

impl Models {
    /// The model `file`, reading it (and reporting its warnings into `warnings`) the first time.
    fn get(
        &mut self,
        project: &Project,
        file: &str,
        warnings: &mut Vec<Diagnostic>,
    ) -> Result<std::rc::Rc<GltfModel>, Diagnostic> {
        if !self.models.contains_key(file) {
            match load_model_within(project, file, &mut self.images) {
                Ok(model) => self.insert(file, model, warnings),
                Err(why) => {
                    self.models.insert(file.to_string(), Err(why));
                }
            }
        }
        self.models[file].clone()
    }

    /// Model `file`, already read; its warnings go into `warnings`.
    fn insert(&mut self, file: &str, model: GltfModel, warnings: &mut Vec<Diagnostic>) {
        warnings.extend(
            (model.warnings.iter())
                .map(|w| Diagnostic::file(file, Severity::Warning, w.clone(), vec![])),
        );
        self.models
            .insert(file.to_string(), Ok(std::rc::Rc::new(model)));
    }

    /// Model `file`, read before this load (to frame its camera): its decoded images count
    /// against this load's budget too, each shared image once.
    fn adopt(&mut self, file: &str, model: GltfModel, warnings: &mut Vec<Diagnostic>) {
        let mut seen = std::collections::HashSet::new();
        for (key, image) in &model.images {
            if seen.insert(Arc::as_ptr(image)) {
                let _ = (self.images).hold(&gltf::part_key(file, key), image.rgba.len() as u64);
            }
        }
        self.insert(file, model, warnings);
    }
}

/// The error for a part key whose part the model lacks (or could not read).
fn no_part(file: &str, part: &str) -> Diagnostic {
    Diagnostic::file(
        file,
        Severity::Error,
        format!("the model has no `{part}` toonbox could read"),
        vec![],
    )
}

/// A mesh loader's warning (they start with the path) as a diagnostic on that file.
pub fn mesh_warning(path: &str, warning: &str) -> Diagnostic {
    let message = warning
        .strip_prefix(&format!("{path}: "))
        .unwrap_or(warning);
    Diagnostic::file(path, Severity::Warning, message, vec![])
}

pub fn load(scene: &Scene, project: &Project) -> SceneAssets {
    load_with(scene, project, SceneAssets::default())
}

/// Like `load`, starting from assets already loaded (e.g. a mesh read to frame its camera).
pub fn load_with(scene: &Scene, project: &Project, assets: SceneAssets) -> SceneAssets {
    load_from(scene, project, assets, Models::default())
}

/// Like `load`, with the glTF model `file` already read (a scene made from it): its parts are
/// taken from `model`, not read again.
pub fn load_with_model(
    scene: &Scene,
    project: &Project,
    file: &str,
    model: GltfModel,
) -> SceneAssets {
    let mut assets = SceneAssets::default();
    let mut models = Models::default();
    models.adopt(file, model, &mut assets.warnings);
    load_from(scene, project, assets, models)
}

fn load_from(
    scene: &Scene,
    project: &Project,
    mut assets: SceneAssets,
    mut models: Models,
) -> SceneAssets {
    // Every object's mesh, and the proxy meshes shading normals are transferred from.
    let proxies = (scene.objects.iter())
        .filter_map(|o| o.shading_normals.as_ref()?.proxy_mesh())
        .map(str::to_string);
    let mesh_paths: Vec<String> = (scene.objects.iter().map(|o| o.mesh.clone()))
        .chain(proxies)
        .collect();
    for mesh_path in &mesh_paths {
        if assets.meshes.contains_key(mesh_path) {
            continue;
        }
        // Tangents when any object placing this mesh has a normal map, switched on or not: the
        // editor switches it live without reloading the mesh.
        let normal_mapped = (scene.objects.iter())
            .filter(|other| other.mesh == *mesh_path)
            .filter_map(|other| scene.materials.get(&other.material))
            .any(|m| m.normal_map.is_some());
        let loaded = match gltf::split_part_key(mesh_path) {
            Some((file, part)) => models
                .get(project, file, &mut assets.warnings)
                .and_then(|model| {
                    model
                        .mesh_for(part, normal_mapped)
                        .ok_or_else(|| no_part(file, part))
                })
                .map(|mesh| LoadedObj {
                    mesh,
                    ..Default::default()
                }),
            None => load_mesh(project, mesh_path, normal_mapped),
        };
        let mesh = match loaded {
            Ok(loaded) => {
                assets
                    .warnings
                    .extend(loaded.warnings.iter().map(|w| mesh_warning(mesh_path, w)));
                loaded.mesh
            }
            Err(why) => {
                assets.warnings.push(
                    Diagnostic {
                        severity: Severity::Warning,
                        ..why
                    }
                    .with_note("showing a unit cube instead"),
                );
                unit_cube()
            }
        };
        assets.meshes.insert(mesh_path.clone(), mesh);
    }
    let mut load_image = |assets: &mut SceneAssets, path: &str| -> Arc<Image> {
        let decoded = match gltf::split_part_key(path) {
            Some((file, part)) => models
                .get(project, file, &mut assets.warnings)
                .and_then(|model| {
                    model
                        .images
                        .get(part)
                        .cloned()
                        .ok_or_else(|| no_part(file, part))
                })
                .map_err(|d| format!("{path}: {}", d.message)),
            None => project.read(path).map_err(|e| e.reason()).and_then(|b| {
                (models.images.decode(&b, path))
                    .map_err(|e| format!("{path}: not a readable image: {e}"))
            }),
        };
        match decoded {
            Ok(img) => img,
            Err(why) => {
                let message = why
                    .strip_prefix(&format!("{path}: "))
                    .unwrap_or(&why)
                    .to_string();
                assets.warnings.push(Diagnostic::file(
                    path,
                    Severity::Warning,
                    message,
                    vec!["showing a checker instead".into()],
                ));
                Arc::new(Image::checker())
            }
        }
    };
    // Every image the scene names once: albedo textures, normal maps, MatCaps and their masks,
    // 2D ramps' rows, the strokes' line texture.
    let textures = scene.materials.values().flat_map(|m| {
        let albedo = match &m.albedo {
            super::Albedo::Texture(p) => Some(p),
            super::Albedo::Color(_) => None,
        };
        let matcap = m.matcap.as_ref();
        [
            albedo,
            m.normal_map.as_ref(),
            matcap.map(|c| &c.texture),
            matcap.and_then(|c| c.mask.as_ref()),
            m.face_shadow.as_ref().map(|f| &f.map),
        ]
    });
    let ramps = scene.ramps.values().map(|r| r.image.as_ref());
    let strokes = std::iter::once(scene.silhouettes.texture.as_ref());
    for path in textures.chain(ramps).chain(strokes).flatten() {
        if !assets.images.contains_key(path) {
            let img = load_image(&mut assets, path);
            assets.images.insert(path.clone(), img);
        }
    }
    if let Some(
        sky @ Sky {
            equirect: Some(path),
            ..
        },
    ) = &scene.sky
    {
        if sky.faces().iter().any(|f| !f.is_empty()) {
            assets.warnings.push(Diagnostic::file(
                "sky",
                Severity::Warning,
                format!(
                    "the sky gives both six faces and an equirect image: the equirect image \
                     {path} is drawn, the faces are not read"
                ),
                vec![],
            ));
        }
        let image = load_image(&mut assets, path);
        let faces = cube_faces_from_equirect(&image);
        let mut it = faces.into_iter().map(Arc::new);
        let checker = Arc::new(Image::checker());
        assets.sky = Some(std::array::from_fn(|_| {
            it.next().unwrap_or_else(|| checker.clone())
        }));
    } else if let Some(sky) = &scene.sky {
        if let Some(missing) = sky.faces().iter().position(|f| f.is_empty()) {
            let name = ["px", "nx", "py", "ny", "pz", "nz"][missing];
            assets.warnings.push(Diagnostic::file(
                "sky",
                Severity::Error,
                format!("the sky has no `{name}` face: give all six (px, nx, py, ny, pz, nz) or one `equirect` image"),
                vec!["showing a checker sky instead".into()],
            ));
        }
        // Faces of one content (a sky's sides are often one picture) share one decoded image.
        let mut faces: Vec<Arc<Image>> = (sky.faces().iter())
            .map(|p| load_image(&mut assets, p))
            .collect();
        let checker = Arc::new(Image::checker());
        // A cube map's faces are square and of one size: anything else is an error, shown as a
        // checker sky (never resized: a 16385×2 face would otherwise inflate all six).
        let first = (faces[0].width, faces[0].height);
        let odd = sky
            .faces()
            .iter()
            .zip(&faces)
            .find(|(_, f)| f.width != f.height || (f.width, f.height) != first)
            .map(|(p, f)| (p.to_string(), f.width, f.height));
        if let Some((path, w, h)) = odd {
            assets.warnings.push(Diagnostic::file(
                &path,
                Severity::Error,
                format!(
                    "sky faces must be square and all of one size: this face is {w}×{h}, the first is {}×{}",
                    first.0, first.1
                ),
                vec!["showing a checker sky instead".into()],
            ));
            // One checker for all six: the same content, one image.
            faces = (0..6).map(|_| checker.clone()).collect();
        }
        let mut it = faces.into_iter();
        assets.sky = Some(std::array::from_fn(|_| {
            it.next().unwrap_or_else(|| checker.clone())
        }));
    }
    warn_of_builtin_fallbacks(scene, project, &mut assets);
    assets.bake_ramps(scene);
    assets
}

/// The triangles the scene's objects draw in all (each object × its mesh's triangles).
fn placed_triangles(scene: &Scene, assets: &SceneAssets) -> usize {
    (scene.objects.iter())
        .filter_map(|o| assets.meshes.get(&o.mesh))
        .map(|m| m.indices.len() / 3)
        .fold(0usize, usize::saturating_add)
}

/// Refuses a scene whose objects place more than `gltf::MAX_PLACED_TRIANGLES` triangles in all
/// (a few objects naming a large mesh each: minutes a frame on a software GPU), naming the count.
pub fn check_placed(path: &str, scene: &Scene, assets: &SceneAssets) -> Result<(), String> {
    let placed = placed_triangles(scene, assets);
    match placed > gltf::MAX_PLACED_TRIANGLES {
        true => Err(format!(
            "{path}: its {} objects place {placed} triangles in all, over toonbox's cap of {} \
             (objects × their meshes' triangles)",
            scene.objects.len(),
            gltf::MAX_PLACED_TRIANGLES
        )),
        false => Ok(()),
    }
}

/// A warning for each file the scene names that the project folder lacks, where the built-in copy
/// is drawn instead (a deleted `assets/meshes/castle.obj` draws the built-in castle).
fn warn_of_builtin_fallbacks(scene: &Scene, project: &Project, assets: &mut SceneAssets) {
    let meshes = (scene.objects.iter())
        .map(|o| gltf::split_part_key(&o.mesh).map_or(o.mesh.as_str(), |(file, _)| file));
    let images = (assets.images.keys())
        .map(|p| gltf::split_part_key(p).map_or(p.as_str(), |(file, _)| file));
    let sky = scene.sky.iter().flat_map(|s| {
        let faces = s.faces().map(str::to_string);
        s.equirect.iter().cloned().chain(faces)
    });
    let named: std::collections::BTreeSet<String> = (meshes.chain(images).map(str::to_string))
        .chain(sky)
        .filter(|p| !p.is_empty())
        .collect();
    for path in named {
        if project.falls_back_to_builtin(&path) {
            assets.warnings.push(Diagnostic::file(
                &path,
                Severity::Warning,
                format!(
                    "not in the project folder ({}): drawing toonbox's built-in {path} instead",
                    project.output_root().display()
                ),
                vec![],
            ));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_image_ramp_bakes_one_atlas_row_per_image_row() {
        let text = r#"Scene(
            cameras: [Camera(name: "c", eye: (0.0, 0.0, 5.0), target: (0.0, 0.0, 0.0))],
            lights: Lights(ambient: Ambient()),
            ramps: {
                "a": Ramp(stops: [Stop(at: 0.0, value: (1.0, 1.0, 1.0))]),
                "b": Ramp(axis: Facing, stops: [], image: "assets/ramps/b.png"),
            },
            materials: {"m": Material(albedo: Color((1.0, 1.0, 1.0)), ramp: "b")},
            objects: [],
        )"#;
        let scene = Scene::parse(text, "test.ron").unwrap();
        // A 2×3 image: three rows, left half dark, right half light, each row its own grey.
        let rgba = [10u8, 60, 110]
            .iter()
            .flat_map(|&v| [v, v, v, 255, v + 100, v + 100, v + 100, 255])
            .collect();
        let mut assets = SceneAssets::default();
        assets.images.insert(
            "assets/ramps/b.png".into(),
            Arc::new(Image {
                width: 2,
                height: 3,
                rgba,
            }),
        );
        assets.bake_ramps(&scene);
        assert_eq!(assets.ramp_rows, ["a", "b", "b", "b"]);
        assert_eq!((assets.ramp_row("b"), assets.ramp_row_count("b")), (1, 3));
        let w = RAMP_WIDTH as usize;
        for (k, v) in [10u8, 60, 110].into_iter().enumerate() {
            let row = &assets.ramp_atlas[(1 + k) * w..(2 + k) * w];
            assert_eq!(row[0], [v, v, v, 255], "row {k}, left");
            assert_eq!(
                row[w - 1],
                [v + 100, v + 100, v + 100, 255],
                "row {k}, right"
            );
        }
    }
}
