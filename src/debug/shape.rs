//! The values a trace can hold: a WGSL type flattened into 32-bit words (what the instrumented
//! shader writes), and those words read back as a JSON value.

use naga::{Scalar, ScalarKind, TypeInner, UniqueArena, VectorSize};
use serde_json::Value;

/// The most words one recorded value may take (a value beyond it is not recorded, and says so).
pub const MAX_WORDS: u32 = 256;
/// The most elements of one array a step shows (the rest are counted).
pub const MAX_ELEMENTS: u32 = 16;

/// One 32-bit scalar as it is written: `f32` and `i32` by their bits, `bool` as 0 or 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    F32,
    I32,
    U32,
    Bool,
}

/// A value's layout in words, in the order the shader writes its scalars.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    Scalar(Kind),
    Vector(u32, Kind),
    /// Columns of `rows` f32 each.
    Matrix {
        columns: u32,
        rows: u32,
    },
    /// The members that can be recorded: (index in the struct, name, shape).
    Struct(Vec<(u32, String, Shape)>),
    /// The first `shown` elements of `length`.
    Array {
        element: Box<Shape>,
        shown: u32,
        length: u32,
    },
}

fn kind(scalar: Scalar) -> Option<Kind> {
    match (scalar.kind, scalar.width) {
        (ScalarKind::Float, 4) => Some(Kind::F32),
        (ScalarKind::Sint, 4) => Some(Kind::I32),
        (ScalarKind::Uint, 4) => Some(Kind::U32),
        (ScalarKind::Bool, _) => Some(Kind::Bool),
        _ => None,
    }
}

fn size(size: VectorSize) -> u32 {
    size as u32
}

impl Shape {
    /// The shape of a value of `inner`, or None where it is not a value the trace records (a
    /// pointer, a texture, a 64-bit or 16-bit scalar, a runtime-sized array) or would take more
    /// than `MAX_WORDS` words.
    pub fn of(types: &UniqueArena<naga::Type>, inner: &TypeInner) -> Option<Shape> {
        let shape = Self::of_inner(types, inner, 0)?;
        (shape.words() <= MAX_WORDS).then_some(shape)
    }

    fn of_inner(types: &UniqueArena<naga::Type>, inner: &TypeInner, depth: u32) -> Option<Shape> {
        if depth > 8 {
            return None;
        }
        Some(match *inner {
            TypeInner::Scalar(s) => Shape::Scalar(kind(s)?),
            TypeInner::Vector { size: n, scalar } => Shape::Vector(size(n), kind(scalar)?),
            TypeInner::Matrix {
                columns,
                rows,
                scalar,
            } if kind(scalar) == Some(Kind::F32) => Shape::Matrix {
                columns: size(columns),
                rows: size(rows),
            },
            TypeInner::Struct { ref members, .. } => Shape::Struct(
                (members.iter().enumerate())
                    .filter_map(|(i, m)| {
                        let shape = Self::of_inner(types, &types[m.ty].inner, depth + 1)?;
                        let name = m.name.clone().unwrap_or_else(|| format!("member{i}"));
                        Some((i as u32, name, shape))
                    })
                    .collect(),
            ),
            TypeInner::Array {
                base,
                size: naga::ArraySize::Constant(length),
                ..
            } => {
                let element = Self::of_inner(types, &types[base].inner, depth + 1)?;
                let length = length.get();
                Shape::Array {
                    element: Box::new(element),
                    shown: length.min(MAX_ELEMENTS),
                    length,
                }
            }
            _ => return None,
        })
    }

    /// How many 32-bit words a value of this shape writes.
    pub fn words(&self) -> u32 {
        match self {
            Shape::Scalar(_) => 1,
            Shape::Vector(n, _) => *n,
            Shape::Matrix { columns, rows } => columns * rows,
            Shape::Struct(members) => members.iter().map(|(_, _, s)| s.words()).sum(),
            Shape::Array { element, shown, .. } => {
                element.words().saturating_mul(*shown).min(MAX_WORDS + 1)
            }
        }
    }

    /// The value of `words` (as many as `words()`), as JSON: numbers, booleans, arrays of them
    /// (vectors; matrices as arrays of columns), objects by member name.
    pub fn decode(&self, words: &[u32]) -> Value {
        let mut at = 0;
        self.decode_at(words, &mut at)
    }

    fn decode_at(&self, words: &[u32], at: &mut usize) -> Value {
        let mut next = |k: Kind| {
            let w = words.get(*at).copied().unwrap_or(0);
            *at += 1;
            scalar(k, w)
        };
        match self {
            Shape::Scalar(k) => next(*k),
            Shape::Vector(n, k) => Value::Array((0..*n).map(|_| next(*k)).collect()),
            Shape::Matrix { columns, rows } => Value::Array(
                (0..*columns)
                    .map(|_| Value::Array((0..*rows).map(|_| next(Kind::F32)).collect()))
                    .collect(),
            ),
            Shape::Struct(members) => Value::Object(
                members
                    .iter()
                    .map(|(_, name, s)| (name.clone(), s.decode_at(words, at)))
                    .collect(),
            ),
            Shape::Array { element, shown, .. } => {
                Value::Array((0..*shown).map(|_| element.decode_at(words, at)).collect())
            }
        }
    }
}

/// One word as the scalar it holds. A float that JSON cannot hold (NaN, infinity) is a string.
pub fn scalar(kind: Kind, word: u32) -> Value {
    match kind {
        Kind::F32 => {
            let x = f32::from_bits(word);
            serde_json::Number::from_f64(x as f64)
                .map_or_else(|| Value::String(format!("{x}")), Value::Number)
        }
        Kind::I32 => Value::from(word as i32),
        Kind::U32 => Value::from(word),
        Kind::Bool => Value::Bool(word != 0),
    }
}

/// The WGSL spelling of a type, for the trace (`vec3<f32>`, `mat4x4<f32>`, a struct's name).
pub fn wgsl_name(types: &UniqueArena<naga::Type>, inner: &TypeInner) -> String {
    let scalar = |s: Scalar| match (s.kind, s.width) {
        (ScalarKind::Float, 4) => "f32".to_string(),
        (ScalarKind::Float, 2) => "f16".to_string(),
        (ScalarKind::Sint, 4) => "i32".to_string(),
        (ScalarKind::Uint, 4) => "u32".to_string(),
        (ScalarKind::Bool, _) => "bool".to_string(),
        (k, w) => format!("{k:?}{}", w * 8).to_lowercase(),
    };
    match *inner {
        TypeInner::Scalar(s) => scalar(s),
        TypeInner::Vector { size: n, scalar: s } => format!("vec{}<{}>", size(n), scalar(s)),
        TypeInner::Matrix {
            columns,
            rows,
            scalar: s,
        } => format!("mat{}x{}<{}>", size(columns), size(rows), scalar(s)),
        TypeInner::Array { base, size: n, .. } => {
            let base = types
                .get_handle(base)
                .map_or_else(|_| "?".to_string(), |t| type_name(types, t));
            match n {
                naga::ArraySize::Constant(n) => format!("array<{base}, {n}>"),
                _ => format!("array<{base}>"),
            }
        }
        TypeInner::Atomic(s) => format!("atomic<{}>", scalar(s)),
        _ => "?".to_string(),
    }
}

/// A named type by its name (undecorated from naga_oil's module suffix), others by their spelling.
pub fn type_name(types: &UniqueArena<naga::Type>, ty: &naga::Type) -> String {
    match &ty.name {
        Some(name) => crate::debug::spans::plain_name(name),
        None => wgsl_name(types, &ty.inner),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_decode_to_json() {
        let shape = Shape::Struct(vec![
            (0, "a".into(), Shape::Vector(3, Kind::F32)),
            (1, "b".into(), Shape::Scalar(Kind::Bool)),
            (2, "c".into(), Shape::Scalar(Kind::I32)),
        ]);
        assert_eq!(shape.words(), 5);
        let words = [1.0f32.to_bits(), 0.5f32.to_bits(), 0, 1, (-3i32) as u32];
        assert_eq!(
            shape.decode(&words),
            serde_json::json!({"a": [1.0, 0.5, 0.0], "b": true, "c": -3})
        );
        assert_eq!(
            scalar(Kind::F32, f32::NAN.to_bits()),
            Value::String("NaN".into())
        );
    }
}
