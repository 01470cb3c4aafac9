//! Post-pass parameter values as scene files store them and the editor edits them: a leaf module
//! that `scene` (the file format), `shader::reflect` (layouts, packing) and `render` (uploads)
//! share, so none of them imports another for this type.

use serde::{Deserialize, Serialize};

use crate::numbers;

/// A post pass's parameter value as the scene file stores it (see `shader::reflect`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum ParamValue {
    F32(#[serde(deserialize_with = "numbers::finite")] f32),
    I32(i32),
    U32(u32),
    Bool(bool),
    Vec2(#[serde(deserialize_with = "numbers::finite_array")] [f32; 2]),
    Vec3(#[serde(deserialize_with = "numbers::finite_array")] [f32; 3]),
    Vec4(#[serde(deserialize_with = "numbers::finite_array")] [f32; 4]),
    Color3(#[serde(deserialize_with = "numbers::finite_array")] [f32; 3]),
    Color4(#[serde(deserialize_with = "numbers::finite_array")] [f32; 4]),
}
