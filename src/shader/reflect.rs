//! Parameter reflection: a post pass's `Params` uniform struct (group 1, binding 0) becomes typed,
//! editable parameters, with ranges, defaults and widget hints from annotations in comments next to
//! each field. Offsets and the struct size come from naga's layout of the module (WGSL alignment
//! rules), never from hand-computed sizes.
//!
//! Annotation syntax (in a `//` comment on the field's line, or on comment lines directly above it):
//! `@range(min, max)`, `@default(v)` or `@default(x, y, z)`, `@step(s)`, `@label("text")`,
//! `@color` (a vec3/vec4 edited with a colour picker), `@bool` (a u32 or i32 shown as a checkbox),
//! `@px` (a length in output pixels: supersampled renders scale it, so a line stays as wide).
//!
//! Values live in the scene file by field name. `merge` keeps a stored value while the field keeps
//! its type, whatever else changes in the struct; a value of the wrong type is dropped with a
//! warning; values of fields that disappeared stay stored, so re-adding the field restores them.

use std::collections::BTreeMap;

use super::Compiled;
use crate::diagnostic::{Diagnostic, Severity};
use crate::param::ParamValue;
use naga::{AddressSpace, ScalarKind, TypeInner, VectorSize};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParamType {
    F32,
    I32,
    U32,
    Bool,
    Vec2,
    Vec3,
    Vec4,
    Color3,
    Color4,
}

impl ParamValue {
    pub fn ty(&self) -> ParamType {
        match self {
            ParamValue::F32(_) => ParamType::F32,
            ParamValue::I32(_) => ParamType::I32,
            ParamValue::U32(_) => ParamType::U32,
            ParamValue::Bool(_) => ParamType::Bool,
            ParamValue::Vec2(_) => ParamType::Vec2,
            ParamValue::Vec3(_) => ParamType::Vec3,
            ParamValue::Vec4(_) => ParamType::Vec4,
            ParamValue::Color3(_) => ParamType::Color3,
            ParamValue::Color4(_) => ParamType::Color4,
        }
    }

    /// The value converted to `ty` when they hold the same data (a vec3 and a colour), else none.
    fn as_type(&self, ty: ParamType) -> Option<ParamValue> {
        match (self, ty) {
            (v, t) if v.ty() == t => Some(v.clone()),
            (ParamValue::Vec3(v), ParamType::Color3) => Some(ParamValue::Color3(*v)),
            (ParamValue::Color3(v), ParamType::Vec3) => Some(ParamValue::Vec3(*v)),
            (ParamValue::Vec4(v), ParamType::Color4) => Some(ParamValue::Color4(*v)),
            (ParamValue::Color4(v), ParamType::Vec4) => Some(ParamValue::Vec4(*v)),
            _ => None,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Widget {
    Slider,
    Drag,
    Checkbox,
    Color,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    pub name: String,
    pub label: String,
    pub ty: ParamType,
    /// Byte offset in the uniform buffer (naga's layout).
    pub offset: u32,
    pub default: ParamValue,
    pub range: Option<(f32, f32)>,
    pub step: Option<f32>,
    pub widget: Widget,
    /// A length in output pixels (`@px`): multiplied by the render's pixel scale when packed.
    pub pixels: bool,
}

#[derive(Debug, Clone, PartialEq)]
pub struct ParamsLayout {
    /// The struct's size in bytes (naga's layout; the buffer is rounded up to 16).
    pub size: u32,
    pub params: Vec<Param>,
}

/// One `@name(args)` annotation.
#[derive(Debug, Clone, PartialEq)]
struct Annotation {
    name: String,
    args: Vec<String>,
}

fn annotations(comment: &str) -> Vec<Annotation> {
    let mut out = Vec::new();
    let mut rest = comment;
    while let Some(at) = rest.find('@') {
        rest = &rest[at + 1..];
        let name: String = rest
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        rest = &rest[name.len()..];
        let mut args = Vec::new();
        if let Some(inner) = rest.strip_prefix('(') {
            // Up to the `)` outside quotes; commas inside quotes are the text's own.
            let (mut quoted, mut start, mut end) = (false, 0, inner.len());
            for (i, c) in inner.char_indices() {
                match c {
                    '"' => quoted = !quoted,
                    ',' if !quoted => {
                        args.push(&inner[start..i]);
                        start = i + 1;
                    }
                    ')' if !quoted => {
                        end = i;
                        break;
                    }
                    _ => {}
                }
            }
            args.push(&inner[start..end]);
            rest = &inner[end..];
        }
        let args: Vec<String> = (args.into_iter())
            .map(|a| a.trim().trim_matches('"').to_string())
            .filter(|a| !a.is_empty())
            .collect();
        if !name.is_empty() {
            out.push(Annotation { name, args });
        }
    }
    out
}

/// The comments that annotate `field` inside the block of `struct_name` in `source`: its line's
/// trailing comment and the comment-only lines directly above. Also the field's byte offset.
fn field_comments(source: &str, struct_name: &str, field: &str) -> (String, Option<usize>) {
    let Some(start) = super::contract::find_code(source, &format!("struct {struct_name}"))
        .or_else(|| super::contract::find_code(source, &format!("uniform {struct_name}")))
    else {
        return (String::new(), None);
    };
    let mut comments: Vec<&str> = Vec::new();
    let mut lines = source[start..].split_inclusive('\n');
    let mut offset = start + lines.next().map_or(0, str::len);
    for line in lines {
        let (code, comment) = line.split_once("//").unwrap_or((line, ""));
        if code.contains('}') {
            break;
        }
        let is_field = code
            .split(|c: char| !(c.is_alphanumeric() || c == '_'))
            .any(|word| word == field);
        if is_field && !code.trim().is_empty() {
            comments.push(comment);
            return (
                comments.join(" "),
                Some(offset + line.len() - line.trim_start().len()),
            );
        }
        if code.trim().is_empty() && !comment.is_empty() {
            comments.push(comment);
        } else {
            comments.clear();
        }
        offset += line.len();
    }
    (String::new(), None)
}

fn numbers(args: &[String]) -> Vec<f32> {
    args.iter().filter_map(|a| a.parse::<f32>().ok()).collect()
}

/// Reflects the `Params` uniform (group 1, binding 0) of a compiled post pass; none if it has none.
pub fn reflect(shader: &Compiled) -> Result<Option<ParamsLayout>, Vec<Diagnostic>> {
    let module = &shader.module;
    let Some((_, var)) = module.global_variables.iter().find(|(_, v)| {
        v.space == AddressSpace::Uniform
            && v.binding
                .as_ref()
                .is_some_and(|b| b.group == 1 && b.binding == 0)
    }) else {
        return Ok(None);
    };
    let ty = &module.types[var.ty];
    let TypeInner::Struct { members, span } = &ty.inner else {
        return Err(vec![Diagnostic::file(
            &shader.path,
            Severity::Error,
            "the group 1 binding 0 uniform must be a struct of parameters",
            vec![],
        )]);
    };
    let struct_name = ty.name.clone().unwrap_or_else(|| "Params".into());
    let mut params = Vec::new();
    let mut errors = Vec::new();
    for member in members {
        let name = member.name.clone().unwrap_or_default();
        let (comment, at) = field_comments(&shader.source, &struct_name, &name);
        let notes = annotations(&comment);
        let has = |n: &str| notes.iter().find(|a| a.name == n);
        let inner = &module.types[member.ty].inner;
        let base = match inner {
            TypeInner::Scalar(s) => match (s.kind, s.width) {
                (ScalarKind::Float, 4) => Some(ParamType::F32),
                (ScalarKind::Sint, 4) => Some(ParamType::I32),
                (ScalarKind::Uint, 4) => Some(ParamType::U32),
                _ => None,
            },
            TypeInner::Vector { size, scalar }
                if scalar.kind == ScalarKind::Float && scalar.width == 4 =>
            {
                Some(match size {
                    VectorSize::Bi => ParamType::Vec2,
                    VectorSize::Tri => ParamType::Vec3,
                    VectorSize::Quad => ParamType::Vec4,
                })
            }
            _ => None,
        };
        let ty = match (base, has("color").is_some(), has("bool").is_some()) {
            (Some(ParamType::Vec3), true, _) => Some(ParamType::Color3),
            (Some(ParamType::Vec4), true, _) => Some(ParamType::Color4),
            (Some(ParamType::U32 | ParamType::I32), _, true) => Some(ParamType::Bool),
            (other, _, _) => other,
        };
        let Some(ty) = ty else {
            let at = at.unwrap_or(0);
            errors.push(Diagnostic::at(&shader.path, &shader.source, at..at, Severity::Error,
                format!("parameter `{name}` has a type the editor cannot show"), "unsupported parameter type",
                vec!["parameters may be f32, i32, u32, vec2/vec3/vec4<f32>; add @color to a vec3/vec4, @bool to a u32".into()]));
            continue;
        };
        let range = has("range")
            .map(|a| numbers(&a.args))
            .filter(|n| n.len() == 2)
            .map(|n| (n[0], n[1]));
        let step = has("step").and_then(|a| numbers(&a.args).first().copied());
        let given = has("default").map(|a| a.args.clone()).unwrap_or_default();
        let nums = numbers(&given);
        let num =
            |i: usize, fallback: f32| nums.get(i).or(nums.first()).copied().unwrap_or(fallback);
        let default = match ty {
            ParamType::F32 => ParamValue::F32(num(0, range.map_or(0.0, |r| r.0))),
            ParamType::I32 => ParamValue::I32(num(0, 0.0) as i32),
            ParamType::U32 => ParamValue::U32(num(0, 0.0).max(0.0) as u32),
            ParamType::Bool => {
                ParamValue::Bool(given.first().is_some_and(|a| a == "true" || a == "1"))
            }
            ParamType::Vec2 => ParamValue::Vec2([num(0, 0.0), num(1, 0.0)]),
            ParamType::Vec3 => ParamValue::Vec3([num(0, 0.0), num(1, 0.0), num(2, 0.0)]),
            ParamType::Vec4 => {
                ParamValue::Vec4([num(0, 0.0), num(1, 0.0), num(2, 0.0), num(3, 0.0)])
            }
            ParamType::Color3 => ParamValue::Color3([num(0, 1.0), num(1, 1.0), num(2, 1.0)]),
            ParamType::Color4 => {
                ParamValue::Color4([num(0, 1.0), num(1, 1.0), num(2, 1.0), num(3, 1.0)])
            }
        };
        let widget = match ty {
            ParamType::Bool => Widget::Checkbox,
            ParamType::Color3 | ParamType::Color4 => Widget::Color,
            _ if range.is_some() => Widget::Slider,
            _ => Widget::Drag,
        };
        let label = has("label")
            .and_then(|a| a.args.first().cloned())
            .unwrap_or_else(|| name.replace('_', " "));
        params.push(Param {
            name,
            label,
            ty,
            offset: member.offset,
            default,
            range,
            step,
            widget,
            pixels: has("px").is_some(),
        });
    }
    if !errors.is_empty() {
        return Err(errors);
    }
    Ok(Some(ParamsLayout {
        size: *span,
        params,
    }))
}

/// The values to use for `layout`: stored ones where they fit, defaults elsewhere. Returns the
/// values and a warning for each stored value dropped for its type.
pub fn merge(
    layout: &ParamsLayout,
    stored: &BTreeMap<String, ParamValue>,
    pass: &str,
) -> (BTreeMap<String, ParamValue>, Vec<String>) {
    let mut values = BTreeMap::new();
    let mut warnings = Vec::new();
    for p in &layout.params {
        let value = match stored.get(&p.name) {
            Some(v) => match v.as_type(p.ty) {
                Some(v) => v,
                None => {
                    warnings.push(format!(
                        "{pass}: the stored value of `{}` is a {:?} but the field is now a {:?}; using the default",
                        p.name,
                        v.ty(),
                        p.ty
                    ));
                    p.default.clone()
                }
            },
            None => p.default.clone(),
        };
        let value = match p.range.and_then(|(lo, hi)| clamped(&value, lo, hi)) {
            Some(inside) => {
                let (lo, hi) = p.range.unwrap_or_default();
                warnings.push(format!(
                    "{pass}: the stored value of `{}` ({value:?}) is outside its @range({lo}, {hi}); clamped to {inside:?}",
                    p.name
                ));
                inside
            }
            None => value,
        };
        values.insert(p.name.clone(), value);
    }
    (values, warnings)
}

/// `value` clamped into `[lo, hi]` (every component), or `None` when it is already inside.
fn clamped(value: &ParamValue, lo: f32, hi: f32) -> Option<ParamValue> {
    let f = |x: f32| x.clamp(lo.min(hi), hi.max(lo));
    let out = match *value {
        ParamValue::F32(x) => ParamValue::F32(f(x)),
        ParamValue::I32(x) => ParamValue::I32(f(x as f32).round() as i32),
        ParamValue::U32(x) => ParamValue::U32(f(x as f32).max(0.0).round() as u32),
        ParamValue::Bool(_) => return None,
        ParamValue::Vec2(v) => ParamValue::Vec2(v.map(f)),
        ParamValue::Vec3(v) => ParamValue::Vec3(v.map(f)),
        ParamValue::Vec4(v) => ParamValue::Vec4(v.map(f)),
        ParamValue::Color3(v) => ParamValue::Color3(v.map(f)),
        ParamValue::Color4(v) => ParamValue::Color4(v.map(f)),
    };
    (out != *value).then_some(out)
}

/// Updates the stored map with `values`, keeping entries of fields the shader no longer has.
pub fn store(stored: &mut BTreeMap<String, ParamValue>, values: &BTreeMap<String, ParamValue>) {
    for (k, v) in values {
        stored.insert(k.clone(), v.clone());
    }
}

/// The uniform buffer's bytes for `values` (little-endian, at naga's offsets, size rounded to 16),
/// `@px` lengths multiplied by `pixel_scale` (1 but for supersampled renders).
pub fn pack(
    layout: &ParamsLayout,
    values: &BTreeMap<String, ParamValue>,
    pixel_scale: f32,
) -> Vec<u8> {
    let mut bytes = vec![0u8; (layout.size.max(16).div_ceil(16) * 16) as usize];
    for p in &layout.params {
        let value = values
            .get(&p.name)
            .and_then(|v| v.as_type(p.ty))
            .unwrap_or_else(|| p.default.clone());
        let value = if p.pixels {
            value.scaled(pixel_scale)
        } else {
            value
        };
        let words: Vec<[u8; 4]> = match value {
            ParamValue::F32(v) => vec![v.to_le_bytes()],
            ParamValue::I32(v) => vec![v.to_le_bytes()],
            ParamValue::U32(v) => vec![v.to_le_bytes()],
            ParamValue::Bool(v) => vec![(v as u32).to_le_bytes()],
            ParamValue::Vec2(v) => v.iter().map(|x| x.to_le_bytes()).collect(),
            ParamValue::Vec3(v) | ParamValue::Color3(v) => {
                v.iter().map(|x| x.to_le_bytes()).collect()
            }
            ParamValue::Vec4(v) | ParamValue::Color4(v) => {
                v.iter().map(|x| x.to_le_bytes()).collect()
            }
        };
        for (i, w) in words.iter().enumerate() {
            let at = p.offset as usize + 4 * i;
            if let Some(slot) = bytes.get_mut(at..at + 4) {
                slot.copy_from_slice(w);
            }
        }
    }
    bytes
}
