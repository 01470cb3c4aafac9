//! The pass registry: every pass toonbox draws, once, with its shader file, its contract and its
//! stage. Nothing else in toonbox knows a pass by a path string: the renderer builds passes from
//! this table, `toonbox check` picks contracts from it, `init` copies the files it names as
//! project-editable, and the library warns about any other file under `shaders/`.
//!
//! Post passes are many files with one contract (`shaders/post/*`); imports live in
//! `shaders/common/`. `role_of` says which of these a project-relative path is.

use super::contract::{self, Contract};
use super::library::is_shader;

/// A pass with a fixed shader file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum PassId {
    /// The lights' shadow maps (`shaders/scene/shadow.wgsl`).
    Shadow,
    /// The toon shading of every object (`shaders/scene/toon.wgsl`).
    Scene,
    /// The screen-space hair shadow on the faces (`shaders/scene/hair_shadow.wgsl`).
    HairShadow,
    /// Inverted-hull outlines (`shaders/scene/hull.wgsl`).
    Hull,
    Sky,
    /// Copies the frame to the window (built in).
    Present,
    SilhouetteExtract,
    SilhouetteDraw,
    Wireframe,
    NormalLines,
    /// Markers where the point and spot lights are (`shaders/debug/light_gizmos.wgsl`).
    LightGizmos,
    /// The post chain: the scene's list of post passes, each a file of `shaders/post/` with the
    /// post contract, drawn one over the other's output.
    Post,
    /// The jump flood a post pass reads as `scene_flood` (`shaders/scene/flood.wgsl`), drawn by the
    /// post chain before each node that reads it.
    Flood,
}

/// When a pass runs in a frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// Shadow maps, before the scene that reads them.
    Shadow,
    Scene,
    /// Inverted-hull outlines, over the scene and before the sky.
    Outline,
    Sky,
    /// Strokes and debug lines over the scene.
    Overlay,
    Post,
    Present,
}

#[derive(Debug, Clone, Copy)]
pub struct Pass {
    pub id: PassId,
    /// Its shader file; for the post chain, the folder of its passes (`file` tells which).
    pub shader: &'static str,
    /// None: an internal pass with its own fixed layouts (checked as plain WGSL).
    pub contract: Option<&'static Contract>,
    pub stage: Stage,
    /// A project's copy of the shader is what draws (otherwise the built-in one always does).
    pub editable: bool,
}

/// Every fixed pass, in frame order.
pub const PASSES: [Pass; 13] = [
    Pass {
        id: PassId::Shadow,
        shader: "shaders/scene/shadow.wgsl",
        contract: None,
        stage: Stage::Shadow,
        editable: false,
    },
    Pass {
        id: PassId::Scene,
        shader: "shaders/scene/toon.wgsl",
        contract: Some(&contract::SCENE),
        stage: Stage::Scene,
        editable: true,
    },
    Pass {
        id: PassId::HairShadow,
        shader: "shaders/scene/hair_shadow.wgsl",
        contract: None,
        stage: Stage::Scene,
        editable: false,
    },
    Pass {
        id: PassId::Hull,
        shader: "shaders/scene/hull.wgsl",
        contract: None,
        stage: Stage::Outline,
        editable: false,
    },
    Pass {
        id: PassId::Sky,
        shader: "shaders/scene/sky.wgsl",
        contract: Some(&contract::SKY),
        stage: Stage::Sky,
        editable: true,
    },
    Pass {
        id: PassId::SilhouetteExtract,
        shader: "shaders/scene/silhouette_extract.wgsl",
        contract: None,
        stage: Stage::Overlay,
        editable: false,
    },
    Pass {
        id: PassId::SilhouetteDraw,
        shader: "shaders/scene/silhouette_draw.wgsl",
        contract: None,
        stage: Stage::Overlay,
        editable: false,
    },
    Pass {
        id: PassId::Wireframe,
        shader: "shaders/debug/wireframe.wgsl",
        contract: None,
        stage: Stage::Overlay,
        editable: false,
    },
    Pass {
        id: PassId::NormalLines,
        shader: "shaders/debug/normals.wgsl",
        contract: None,
        stage: Stage::Overlay,
        editable: false,
    },
    Pass {
        id: PassId::LightGizmos,
        shader: "shaders/debug/light_gizmos.wgsl",
        contract: None,
        stage: Stage::Overlay,
        editable: false,
    },
    Pass {
        id: PassId::Post,
        shader: POST_DIR,
        contract: Some(&contract::POST),
        stage: Stage::Post,
        editable: true,
    },
    Pass {
        id: PassId::Flood,
        shader: "shaders/scene/flood.wgsl",
        contract: None,
        stage: Stage::Post,
        editable: false,
    },
    Pass {
        id: PassId::Present,
        shader: "shaders/scene/present.wgsl",
        contract: Some(&contract::PRESENT),
        stage: Stage::Present,
        editable: false,
    },
];

impl Pass {
    /// The pass's one shader file; none for the post chain, whose passes are the files of its
    /// folder (`POST_DIR`).
    pub fn file(&self) -> Option<&'static str> {
        (self.id != PassId::Post).then_some(self.shader)
    }
}

/// The folder of post passes (one contract, any number of files).
pub const POST_DIR: &str = "shaders/post";
/// The folder of importable modules.
pub const IMPORT_DIR: &str = "shaders/common";

impl PassId {
    pub const ALL: [PassId; 13] = [
        PassId::Shadow,
        PassId::Scene,
        PassId::HairShadow,
        PassId::Hull,
        PassId::Sky,
        PassId::Present,
        PassId::SilhouetteExtract,
        PassId::SilhouetteDraw,
        PassId::Wireframe,
        PassId::NormalLines,
        PassId::LightGizmos,
        PassId::Post,
        PassId::Flood,
    ];

    pub fn pass(self) -> &'static Pass {
        PASSES
            .iter()
            .find(|p| p.id == self)
            .unwrap_or_else(|| unreachable!("every PassId is in PASSES"))
    }

    pub fn shader(self) -> &'static str {
        self.pass().shader
    }
}

/// What a shader file is to toonbox.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    Pass(PassId),
    /// A file directly in `shaders/post/`.
    Post,
    /// A file directly in `shaders/common/`.
    Import,
}

impl Role {
    /// The contract a file in this role compiles against (none: plain WGSL or an internal pass).
    pub fn contract(self) -> Option<&'static Contract> {
        match self {
            Role::Pass(id) => id.pass().contract,
            Role::Post => Some(&contract::POST),
            Role::Import => None,
        }
    }

    /// Whether a project's copy of a file in this role is what toonbox compiles.
    pub fn editable(self) -> bool {
        match self {
            Role::Pass(id) => id.pass().editable,
            Role::Post | Role::Import => true,
        }
    }
}

/// The role of a project-relative shader path; none for any other file.
pub fn role_of(path: &str) -> Option<Role> {
    let path = path.trim_start_matches("./");
    if let Some(pass) = PASSES.iter().find(|p| p.file() == Some(path)) {
        return Some(Role::Pass(pass.id));
    }
    let (dir, name) = path.rsplit_once('/')?;
    if !is_shader(name) {
        return None;
    }
    match dir {
        POST_DIR => Some(Role::Post),
        IMPORT_DIR => Some(Role::Import),
        _ => None,
    }
}

/// The contract of a project-relative shader path, or none (checked as plain WGSL).
pub fn contract_for(path: &str) -> Option<&'static Contract> {
    role_of(path).and_then(Role::contract)
}

/// Whether a project's copy of this file is what toonbox compiles (what `init` copies).
pub fn is_editable(path: &str) -> bool {
    role_of(path).is_some_and(Role::editable)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_built_in_shader_has_a_role() {
        for (path, _) in crate::project::BUILTIN_FILES {
            if is_shader(path) {
                assert!(role_of(path).is_some(), "{path} is in no registry role");
            }
        }
    }

    #[test]
    fn roles_of_paths() {
        assert_eq!(
            role_of("shaders/scene/toon.wgsl"),
            Some(Role::Pass(PassId::Scene))
        );
        assert_eq!(role_of("shaders/post/edges.wgsl"), Some(Role::Post));
        assert_eq!(role_of("shaders/post/sub/edges.wgsl"), None);
        assert_eq!(role_of("shaders/post/.edges.wgsl.swp"), None);
        assert_eq!(role_of("shaders/common/post.wgsl"), Some(Role::Import));
        assert!(is_editable("shaders/scene/sky.wgsl"));
        assert!(!is_editable("shaders/scene/present.wgsl"));
        assert!(!is_editable("shaders/notes.wgsl"));
    }
}
