//! Tests of toonbox as a library, one binary (one GPU device) for all: rendering against goldens and analytic geometry, the document and live reload, scenes, meshes, models, shaders, and property tests of hostile input.
//!
//! One binary per area keeps the build to a few links (see `.ci/run`); each file is a module.

#[path = "../common/mod.rs"]
mod common;

mod architecture;
mod builtin;
mod debugger;
mod document;
mod face_shadow;
mod formats;
mod gizmos;
mod gltf;
mod golden;
mod incremental;
mod inspect;
mod lines;
mod looks;
mod memory;
mod mesh;
mod post_chain;
mod properties;
mod reflect;
mod reload;
mod scene;
mod shader_corpus;
mod silhouette;
mod sky;
mod stylised;
mod toon_shading;
mod uniform_branches;
