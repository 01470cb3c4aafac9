//! The vocabulary between the document and the renderer: what a frame's inputs are (`Inputs`),
//! what changed since the last frame (`Changes`), and where a problem comes from (`Source`).
//!
//! A leaf: `document` produces these, `render` consumes them, and neither imports the other.

use std::collections::BTreeSet;

use crate::scene::Scene;
use crate::scene::assets::SceneAssets;
use crate::shader::Library;

/// Everything a frame is made from: the scene, its loaded assets, and the shader library of its
/// project. Borrowed from the `Document` that owns them.
#[derive(Clone, Copy)]
pub struct Inputs<'a> {
    pub scene: &'a Scene,
    pub assets: &'a SceneAssets,
    pub library: &'a Library,
}

/// What changed since the last frame. `Document::poll` returns it; `Renderer::apply` rebuilds
/// exactly what depends on it.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct Changes {
    /// Project-relative files whose content changed on disk (shaders, the scene file, assets).
    pub files: BTreeSet<String>,
    /// The scene was replaced (re-parsed, restored, opened): everything scene-derived rebuilds.
    pub scene: bool,
    /// The assets were reloaded (a texture, mesh or sky face changed on disk).
    pub assets: bool,
    /// Objects, lights, materials or silhouette settings were edited (the loaded assets hold).
    pub objects: bool,
    /// Ramp stops were edited.
    pub ramps: bool,
    /// The chain's order, enabled flags or entries changed, from this node on (the nodes before it
    /// are as they were).
    pub chain: Option<usize>,
    /// Parameter values edited in place: (node, field name).
    pub params: Vec<(usize, String)>,
    /// Files whose events were dropped because their content had not changed.
    pub unchanged: Vec<String>,
}

impl Changes {
    /// Whether anything the frame depends on changed.
    pub fn any(&self) -> bool {
        !self.files.is_empty()
            || self.scene
            || self.assets
            || self.objects
            || self.ramps
            || self.chain.is_some()
            || !self.params.is_empty()
    }

    /// Adds `other`'s changes to these.
    pub fn merge(&mut self, other: Changes) {
        self.files.extend(other.files);
        self.scene |= other.scene;
        self.assets |= other.assets;
        self.objects |= other.objects;
        self.ramps |= other.ramps;
        self.chain = match (self.chain, other.chain) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        };
        for p in other.params {
            if !self.params.contains(&p) {
                self.params.push(p);
            }
        }
        self.unchanged.extend(other.unchanged);
    }

    /// Whether a shader file changed.
    pub fn shaders(&self) -> bool {
        self.files.iter().any(|f| f.starts_with("shaders/"))
    }
}

/// Where a problem comes from: the key of the document's problem store. A fix replaces exactly
/// the problems of its source.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Source {
    /// A project file (project-relative): a shader pass (its imports' errors included), the scene
    /// file, an unused shader.
    File(String),
    /// The scene's contents (too many lights, …).
    Scene,
    /// Loading the scene's assets (missing textures, meshes substituted).
    Assets,
    /// The device: its limits (textures downscaled) and the passes it cannot run.
    Gpu,
}
