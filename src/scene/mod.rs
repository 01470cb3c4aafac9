//! The scene model: what `scenes/*.ron` files hold, and loading them with precise errors.
//!
//! A scene is plain data (serde + RON): named cameras, the lights of the reference (one ambient, any
//! number of directional, point and spot lights), shade ramps as colour stops, materials, objects
//! (mesh path + transform + material) and the sky's six cube faces. Colours are written as sRGB, as
//! colour pickers show them; ramps are linear multipliers (see `ramp`). Asset paths are relative to
//! the scene's project folder (see `project`). Loading the assets themselves (and their placeholders)
//! is `assets`' job; this module only parses and checks the description.

pub mod assets;
pub mod decoded;
pub mod edges;
pub mod face_shadow;
pub mod generate;
pub mod gltf;
pub mod image;
pub mod lights;
pub mod lines;
pub mod linking;
pub mod mesh;
pub mod model;
pub mod normal_transfer;
pub mod obj;
pub mod ramp;
pub mod shading;
pub mod silhouettes;
mod tangents;

use std::collections::BTreeMap;

use glam::{EulerRot, Mat4, Quat, Vec3};
use serde::{Deserialize, Serialize};
use thiserror::Error;

pub use crate::numbers;
pub use crate::param::ParamValue;
use crate::project;
pub use crate::project::Project;
pub use lights::{Ambient, Attenuation, Directional, Lights, Point, Spot};
pub use lines::{Line, Outline, OutlineSpace, WidthChannel};
pub use ramp::{Ramp, RampAxis, RampMode, Stop};
pub use shading::{
    HairShadow, HatchSpace, Hatching, LightColor, Matcap, MatcapBlend, Rim, RimMask, ShadowMap,
};
pub use silhouettes::{SilhouetteMethod, Silhouettes};

/// An sRGB colour as written in scene files, components 0..1.
pub type Srgb = [f32; 3];

/// Converts an sRGB colour to linear RGB.
pub fn srgb_to_linear(c: Srgb) -> [f32; 3] {
    c.map(crate::color::srgb_to_linear)
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Camera {
    pub name: String,
    #[serde(deserialize_with = "numbers::vec3")]
    pub eye: Vec3,
    #[serde(deserialize_with = "numbers::vec3")]
    pub target: Vec3,
    #[serde(default = "default_fov", deserialize_with = "numbers::angle")]
    pub fov_y_deg: f32,
    #[serde(default = "default_near", deserialize_with = "numbers::distance")]
    pub near: f32,
    #[serde(default = "default_far", deserialize_with = "numbers::distance")]
    pub far: f32,
}

fn default_fov() -> f32 {
    45.0
}
fn default_near() -> f32 {
    0.1
}
fn default_far() -> f32 {
    500.0
}
fn one() -> f32 {
    1.0
}
fn white() -> Srgb {
    [1.0; 3]
}

impl Camera {
    /// What a camera's numbers must satisfy beyond their own ranges (`numbers`): a scene file's
    /// cameras and a screenshot's both pass through here.
    pub fn check(&self) -> Result<(), String> {
        if self.near >= self.far {
            return Err(format!(
                "expected near < far, found near {} and far {}",
                self.near, self.far
            ));
        }
        if (self.eye - self.target).length() <= 1e-6 * self.eye.abs().max_element().max(1.0) {
            return Err("eye and target coincide: the camera looks nowhere".into());
        }
        Ok(())
    }

    pub fn view(&self) -> Mat4 {
        // Looking straight up or down, Y cannot be "up": use Z there.
        let forward = (self.target - self.eye).normalize_or_zero();
        let up = if forward.cross(Vec3::Y).length_squared() < 1e-8 {
            Vec3::Z
        } else {
            Vec3::Y
        };
        Mat4::look_at_rh(self.eye, self.target, up)
    }
    /// Perspective projection with wgpu's 0..1 depth range.
    pub fn projection(&self, aspect: f32) -> Mat4 {
        Mat4::perspective_rh(self.fov_y_deg.to_radians(), aspect, self.near, self.far)
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Albedo {
    Color(#[serde(deserialize_with = "numbers::color")] Srgb),
    /// An sRGB PNG, path relative to the project.
    Texture(String),
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    pub albedo: Albedo,
    /// A tangent-space normal map (PNG, linear), path relative to the project.
    #[serde(default)]
    pub normal_map: Option<String>,
    /// Switches this material's normal map on or off without removing it.
    #[serde(default = "yes")]
    pub normal_mapping: bool,
    #[serde(default = "default_ka", deserialize_with = "numbers::non_negative")]
    pub ka: f32,
    #[serde(default = "one", deserialize_with = "numbers::non_negative")]
    pub kd: f32,
    #[serde(default, deserialize_with = "numbers::non_negative")]
    pub ks: f32,
    #[serde(
        default = "default_shininess",
        deserialize_with = "numbers::non_negative"
    )]
    pub shininess: f32,
    /// The ramp the diffuse term goes through.
    pub ramp: String,
    /// The ramp the specular term goes through; defaults to `ramp`.
    #[serde(default)]
    pub specular_ramp: Option<String>,
    /// Added to the diffuse ramp coordinate before the lookup: moves the band boundaries toward the
    /// light (negative) or away from it (positive), as MToon's shading shift does.
    #[serde(default, deserialize_with = "numbers::shift")]
    pub shading_shift: f32,
    /// Added to the specular coordinate (R·V)^n: a larger (positive) or smaller highlight with the
    /// same ramp.
    #[serde(default, deserialize_with = "numbers::shift")]
    pub specular_shift: f32,
    /// The width of every band edge, in ramp coordinate: 0 is razor-hard, 0.2 soft. The ramp is
    /// averaged over this width around the coordinate, so a step ramp stays a step ramp.
    #[serde(default, deserialize_with = "numbers::unit")]
    pub feather: f32,
    /// A rim light (none by default).
    #[serde(default)]
    pub rim: Option<Rim>,
    /// An inverted-hull outline (none by default).
    #[serde(default)]
    pub outline: Option<Outline>,
    /// This material's line colour and width in the edge detector (none: the pass's own).
    #[serde(default)]
    pub line: Option<Line>,
    /// Pen hatching by the lit ramp coordinate (none by default).
    #[serde(default)]
    pub hatching: Option<Hatching>,
    /// Which terms the light's colour tints (all but the rim by default).
    #[serde(default)]
    pub light_color: LightColor,
    /// A MatCap looked up by the view-space normal (none by default).
    #[serde(default)]
    pub matcap: Option<Matcap>,
    /// A face shadow from a threshold map in place of N·L for directional lights (none by
    /// default; see `face_shadow`).
    #[serde(default)]
    pub face_shadow: Option<face_shadow::FaceShadow>,
    /// This material (hair) casts the screen-space hair shadow.
    #[serde(default)]
    pub casts_hair_shadow: bool,
    /// This material (a face) receives the hair shadow (none by default).
    #[serde(default)]
    pub hair_shadow: Option<HairShadow>,
}

fn yes() -> bool {
    true
}
fn default_ka() -> f32 {
    1.0
}
fn default_shininess() -> f32 {
    32.0
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Object {
    pub name: String,
    /// An OBJ file, path relative to the project.
    pub mesh: String,
    pub material: String,
    #[serde(default, deserialize_with = "numbers::vec3")]
    pub position: Vec3,
    /// Euler angles in degrees, applied Y, then X, then Z.
    #[serde(default, deserialize_with = "numbers::vec3")]
    pub rotation_deg: Vec3,
    #[serde(default = "unit_scale", deserialize_with = "numbers::vec3")]
    pub scale: Vec3,
    /// Hidden objects are kept in the scene but not drawn.
    #[serde(default = "yes")]
    pub visible: bool,
    /// The object darkens what lies behind it in a light's shadow map.
    #[serde(default = "yes")]
    pub cast_shadows: bool,
    /// Shadows fall on the object.
    #[serde(default = "yes")]
    pub receive_shadows: bool,
    /// Which wide (jump-flood) outline pass outlines this object: a `wide_outline` pass whose
    /// `group` is 0 outlines every object, one whose group is g only objects with group g.
    #[serde(default)]
    pub outline_group: u32,
    /// Names a light's `lights_only` / `shadows_only` may give to take this object with others.
    #[serde(default)]
    pub groups: Vec<String>,
    /// Shading normals from a smooth proxy (the scene pass only; see `normal_transfer`).
    #[serde(default)]
    pub shading_normals: Option<normal_transfer::ShadingNormals>,
}

fn unit_scale() -> Vec3 {
    Vec3::ONE
}

impl Object {
    pub fn transform(&self) -> Mat4 {
        let r = self.rotation_deg;
        let rotation = Quat::from_euler(
            EulerRot::YXZ,
            r.y.to_radians(),
            r.x.to_radians(),
            r.z.to_radians(),
        );
        Mat4::from_scale_rotation_translation(self.scale, rotation, self.position)
    }
}

/// The sky: the six faces of a cube map, in wgpu's layer order, or one equirectangular
/// (longitude × latitude, 2:1) image that toonbox turns into the six faces.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sky {
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub px: String,
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub nx: String,
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub py: String,
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub ny: String,
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub pz: String,
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub nz: String,
    /// One equirectangular image instead of the faces (its centre looks along −Z, its top row is
    /// straight up).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub equirect: Option<String>,
}

impl Sky {
    pub fn faces(&self) -> [&str; 6] {
        [&self.px, &self.nx, &self.py, &self.ny, &self.pz, &self.nz]
    }
}

/// One entry of the post-processing chain: a shader under `shaders/post/`, whether it runs, and
/// the values of its reflected parameters by field name.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PostPass {
    pub shader: String,
    #[serde(default = "yes")]
    pub enabled: bool,
    #[serde(default)]
    pub params: BTreeMap<String, ParamValue>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    pub cameras: Vec<Camera>,
    pub lights: Lights,
    pub ramps: BTreeMap<String, Ramp>,
    pub materials: BTreeMap<String, Material>,
    pub objects: Vec<Object>,
    #[serde(default)]
    pub sky: Option<Sky>,
    /// The post-processing chain, in order.
    #[serde(default)]
    pub post: Vec<PostPass>,
    #[serde(default)]
    pub silhouettes: Silhouettes,
}

/// An error at the first place `needle` occurs in `text` (its line and column), or for the whole
/// file when it does not occur.
fn located(text: &str, needle: &str, path: &str, message: String) -> SceneError {
    match text.find(needle) {
        Some(at) => {
            let before = &text[..at];
            let line = before.matches('\n').count() + 1;
            let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
            SceneError::Syntax {
                path: path.into(),
                line,
                column,
                message,
            }
        }
        None => SceneError::Invalid {
            path: path.into(),
            message,
        },
    }
}

/// A scene file that could not be used, with where and why.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SceneError {
    #[error("{path}:{line}:{column}: {message}")]
    Syntax {
        path: String,
        line: usize,
        column: usize,
        message: String,
    },
    #[error("{path}: {message}")]
    Invalid { path: String, message: String },
}

impl Scene {
    /// The built-in islands scene.
    pub fn builtin() -> Scene {
        let text = project::builtin(project::DEFAULT_SCENE).unwrap_or_default();
        // The embedded scene is checked by the tests; failing here is a build defect, not user input.
        Scene::parse(&String::from_utf8_lossy(text), project::DEFAULT_SCENE)
            .expect("the built-in scene parses (tested)")
    }

    /// Parses and checks a scene; `path` is only used in messages.
    pub fn parse(text: &str, path: &str) -> Result<Scene, SceneError> {
        let text = crate::files::strip_bom(text);
        let scene: Scene = ron::Options::default()
            .with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
            .from_str(text)
            .map_err(|e| SceneError::Syntax {
                path: path.into(),
                line: e.position.line,
                column: e.position.col,
                message: e.code.to_string(),
            })?;
        scene.check(path, text)?;
        Ok(scene)
    }

    /// Reads and parses a scene file from disk.
    pub fn load(path: &std::path::Path) -> Result<Scene, SceneError> {
        Scene::load_with_text(path).map(|(scene, _)| scene)
    }

    /// `load`, also giving the text read (what a document hashes to notice a real change).
    pub fn load_with_text(path: &std::path::Path) -> Result<(Scene, String), SceneError> {
        let shown = path.display().to_string();
        let text = crate::files::read_text(path, crate::files::FileKind::Scene).map_err(|e| {
            SceneError::Invalid {
                path: shown.clone(),
                message: e
                    .to_string()
                    .strip_prefix(&format!("{shown}: "))
                    .map(str::to_string)
                    .unwrap_or_else(|| e.to_string()),
            }
        })?;
        Scene::parse(&text, &shown).map(|scene| (scene, text))
    }

    pub fn to_ron(&self) -> String {
        ron::ser::to_string_pretty(self, ron::ser::PrettyConfig::default().struct_names(true))
            .unwrap_or_default()
    }

    pub fn camera(&self, name: Option<&str>) -> Option<&Camera> {
        match name {
            Some(n) => self.cameras.iter().find(|c| c.name == n),
            None => self.cameras.first(),
        }
    }

    /// Cross-references: materials name existing ramps, objects existing materials, numbers are sane.
    fn check(&self, path: &str, text: &str) -> Result<(), SceneError> {
        let invalid = |message: String| SceneError::Invalid {
            path: path.into(),
            message,
        };
        if self.cameras.is_empty() {
            return Err(invalid(
                "the scene has no camera: add one to `cameras`".into(),
            ));
        }
        if self.objects.len() > crate::scene::gltf::MAX_INSTANCES {
            return Err(invalid(format!(
                "the scene has {} objects, over toonbox's cap of {}",
                self.objects.len(),
                crate::scene::gltf::MAX_INSTANCES
            )));
        }
        // `--camera NAME` and the editor pick cameras by name: two of one name, and one of them
        // could never be picked.
        let mut camera_names = std::collections::HashSet::new();
        if let Some(twice) = (self.cameras.iter()).find(|c| !camera_names.insert(c.name.as_str())) {
            return Err(located(
                text,
                &format!("\"{}\"", twice.name),
                path,
                format!(
                    "two cameras are named \"{}\": camera names must be unique (--camera picks one by name)",
                    crate::text::shown(&twice.name)
                ),
            ));
        }
        let ramp_exists = |r: &str, who: String| {
            if self.ramps.contains_key(r) {
                Ok(())
            } else {
                let known: Vec<&str> = self.ramps.keys().map(String::as_str).collect();
                Err(invalid(format!(
                    "{who} uses ramp \"{r}\", which is not in `ramps` (have: {})",
                    known.join(", ")
                )))
            }
        };
        for (name, m) in &self.materials {
            ramp_exists(&m.ramp, format!("material \"{name}\""))?;
            if let Some(s) = &m.specular_ramp {
                ramp_exists(s, format!("material \"{name}\""))?;
            }
            if let Some(r) = m.rim.as_ref().and_then(|rim| rim.ramp.as_deref()) {
                ramp_exists(r, format!("the rim of material \"{name}\""))?;
            }
        }
        for (name, ramp) in &self.ramps {
            let located_at = |message: String| {
                located(
                    text,
                    &format!("\"{name}\""),
                    path,
                    format!("ramp \"{name}\": {message}"),
                )
            };
            if ramp.axis.is_none() && (!ramp.rows.is_empty() || ramp.image.is_some()) {
                return Err(located_at(
                    "has more than one row but no second axis: add `axis: Depth(near: .., far: ..)` or `axis: Facing`".into(),
                ));
            }
            if let Some(ramp::RampAxis::Depth { near, far }) = ramp.axis
                && near >= far
            {
                return Err(located_at(format!(
                    "expected a Depth axis with near < far, found near {near} and far {far}"
                )));
            }
            if ramp.rows.len() >= ramp::MAX_RAMP_ROWS {
                return Err(located_at(format!(
                    "has {} rows; a ramp has at most {}",
                    ramp.rows.len() + 1,
                    ramp::MAX_RAMP_ROWS
                )));
            }
        }
        let l = &self.lights;
        let maps = (l.directional.iter().map(|d| ("directional", d.shadow_map)))
            .chain(l.point.iter().map(|p| ("point", p.shadow_map)))
            .chain(l.spot.iter().map(|s| ("spot", s.shadow_map)));
        for (kind, map) in maps {
            if !shading::SHADOW_RESOLUTION.contains(&map.resolution) {
                return Err(located(
                    text,
                    "resolution",
                    path,
                    format!(
                        "a {kind} light's shadow_map resolution must be in {}..={}, found {}",
                        shading::SHADOW_RESOLUTION.start(),
                        shading::SHADOW_RESOLUTION.end(),
                        map.resolution
                    ),
                ));
            }
        }
        for (name, m) in &self.materials {
            if let Some(h) = m
                .hatching
                .as_ref()
                .filter(|h| !shading::HATCH_TONES.contains(&h.tones))
            {
                return Err(located(
                    text,
                    "tones",
                    path,
                    format!(
                        "material \"{name}\": hatching tones must be in {}..={}, found {}",
                        shading::HATCH_TONES.start(),
                        shading::HATCH_TONES.end(),
                        h.tones
                    ),
                ));
            }
        }
        if let Some(r) = &self.lights.attenuation_ramp {
            ramp_exists(r, "lights.attenuation_ramp".into())?;
        }
        for o in &self.objects {
            if !self.materials.contains_key(&o.material) {
                return Err(invalid(format!(
                    "object \"{}\" uses material \"{}\", which is not in `materials`",
                    o.name, o.material
                )));
            }
            if let Some(normals) = &o.shading_normals {
                normals.check().map_err(|message| {
                    let needle = format!("\"{}\"", o.name);
                    located(
                        text,
                        &needle,
                        path,
                        format!("object \"{}\": shading_normals: {message}", o.name),
                    )
                })?;
            }
        }
        for c in &self.cameras {
            c.check().map_err(|message| {
                let needle = format!("\"{}\"", c.name);
                located(
                    text,
                    &needle,
                    path,
                    format!("camera \"{}\": {message}", c.name),
                )
            })?;
        }
        Ok(())
    }
}
