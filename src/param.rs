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

impl ParamValue {
    /// A length scaled by `k` (floats and float vectors; integers, flags and colours as they are).
    pub fn scaled(self, k: f32) -> ParamValue {
        match self {
            ParamValue::F32(x) => ParamValue::F32(x * k),
            ParamValue::Vec2(v) => ParamValue::Vec2(v.map(|x| x * k)),
            ParamValue::Vec3(v) => ParamValue::Vec3(v.map(|x| x * k)),
            ParamValue::Vec4(v) => ParamValue::Vec4(v.map(|x| x * k)),
            other => other,
        }
    }
}
