//! VRM's MToon material parameters, from VRM 1.0's `VRMC_materials_mtoon` material extension or
//! VRM 0.x's root `VRM.materialProperties` (matched to materials by name). Only what toonbox can
//! show is read: lit and shade colours, shading shift and toony, the parametric rim, the outline,
//! the MatCap; UV animation and the rest are named in `ignored`.

use std::collections::BTreeMap;

use serde_json::Value;

/// How MToon draws its outline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum OutlineMode {
    None,
    /// Width in metres.
    World(f32),
    /// Width as a fraction of the screen's height.
    Screen(f32),
}

/// The MToon parameters toonbox maps (colours linear).
#[derive(Debug, Clone, PartialEq)]
pub struct MToon {
    pub lit: [f32; 3],
    pub shade: [f32; 3],
    /// Added to N·L before the shade/lit transition (−1..1).
    pub shading_shift: f32,
    /// 0: a smooth transition over all of N·L, 1: a hard edge.
    pub shading_toony: f32,
    pub rim_color: [f32; 3],
    pub rim_fresnel_power: f32,
    pub rim_lift: f32,
    pub outline: OutlineMode,
    pub outline_color: [f32; 3],
    /// The MatCap's glTF texture index (VRM 1.0's `matcapTexture`, VRM 0.x's `_SphereAdd`), added.
    pub matcap_texture: Option<usize>,
    /// What multiplies the MatCap (linear; VRM 1.0's `matcapFactor`).
    pub matcap_factor: [f32; 3],
    /// MToon features the material uses that toonbox does not map.
    pub ignored: Vec<&'static str>,
}

impl Default for MToon {
    fn default() -> MToon {
        MToon {
            lit: [1.0; 3],
            shade: [0.0; 3],
            shading_shift: 0.0,
            shading_toony: 0.9,
            rim_color: [0.0; 3],
            rim_fresnel_power: 5.0,
            rim_lift: 0.0,
            outline: OutlineMode::None,
            outline_color: [0.0; 3],
            matcap_texture: None,
            matcap_factor: [1.0; 3],
            ignored: Vec::new(),
        }
    }
}

impl MToon {
    /// With the lit colour taken from the glTF material's base colour factor (linear), as VRM 1.0
    /// defines it and VRM 0.x exporters write it.
    pub fn with_lit(mut self, base_color: [f32; 4]) -> MToon {
        self.lit = [base_color[0], base_color[1], base_color[2]];
        self
    }
}

fn number(v: &Value, key: &str) -> Option<f32> {
    v.get(key)?
        .as_f64()
        .map(|f| f as f32)
        .filter(|f| f.is_finite())
}

/// A texture-info object's texture index (`{"index": N}`).
fn texture_index(info: Option<&Value>) -> Option<usize> {
    let index = info?.get("index")?.as_u64()?;
    usize::try_from(index).ok()
}

fn color3(v: &Value, key: &str) -> Option<[f32; 3]> {
    let a = v.get(key)?.as_array()?;
    let c = |i: usize| {
        a.get(i)?
            .as_f64()
            .map(|f| (f as f32).clamp(0.0, 64.0))
            .filter(|f| f.is_finite())
    };
    Some([c(0)?, c(1)?, c(2)?])
}

/// A VRM 1.0 material's MToon, when it has the extension.
pub(super) fn vrm1_material(material: &gltf::Material) -> Option<MToon> {
    let ext = material.extension_value("VRMC_materials_mtoon")?;
    let mut m = MToon::default();
    if let Some(c) = color3(ext, "shadeColorFactor") {
        m.shade = c;
    }
    m.shading_shift = number(ext, "shadingShiftFactor")
        .unwrap_or(0.0)
        .clamp(-1.0, 1.0);
    m.shading_toony = number(ext, "shadingToonyFactor")
        .unwrap_or(0.9)
        .clamp(0.0, 1.0);
    if let Some(c) = color3(ext, "parametricRimColorFactor") {
        m.rim_color = c;
    }
    m.rim_fresnel_power = number(ext, "parametricRimFresnelPowerFactor")
        .unwrap_or(5.0)
        .clamp(0.0, 100.0);
    m.rim_lift = number(ext, "parametricRimLiftFactor")
        .unwrap_or(0.0)
        .clamp(-1.0, 1.0);
    let width = number(ext, "outlineWidthFactor")
        .unwrap_or(0.0)
        .clamp(0.0, 1.0);
    m.outline = match ext.get("outlineWidthMode").and_then(Value::as_str) {
        Some("worldCoordinates") if width > 0.0 => OutlineMode::World(width),
        Some("screenCoordinates") if width > 0.0 => OutlineMode::Screen(width),
        _ => OutlineMode::None,
    };
    if let Some(c) = color3(ext, "outlineColorFactor") {
        m.outline_color = c;
    }
    m.matcap_texture = texture_index(ext.get("matcapTexture"));
    if let Some(c) = color3(ext, "matcapFactor") {
        m.matcap_factor = c;
    }
    let scrolls = [
        "uvAnimationScrollXSpeedFactor",
        "uvAnimationScrollYSpeedFactor",
        "uvAnimationRotationSpeedFactor",
    ];
    if scrolls
        .iter()
        .any(|k| number(ext, k).is_some_and(|s| s != 0.0))
    {
        m.ignored.push("UV animation");
    }
    Some(m)
}

/// sRGB → linear, for VRM 0.x's colours (stored as Unity's gamma-space colours).
fn linear(c: [f32; 3]) -> [f32; 3] {
    c.map(crate::color::srgb_to_linear)
}

/// VRM 0.x's MToon material properties by glTF material index (matched by name, else by
/// position).
pub(super) fn vrm0_materials(document: &gltf::Document) -> BTreeMap<usize, MToon> {
    let mut out = BTreeMap::new();
    let Some(props) = document
        .extension_value("VRM")
        .and_then(|v| v.get("materialProperties"))
        .and_then(Value::as_array)
    else {
        return out;
    };
    let names: Vec<Option<&str>> = document.materials().map(|m| m.name()).collect();
    for (position, p) in props.iter().enumerate() {
        if p.get("shader").and_then(Value::as_str) != Some("VRM/MToon") {
            continue;
        }
        let name = p.get("name").and_then(Value::as_str);
        let index = names
            .iter()
            .position(|n| n.is_some() && *n == name)
            .unwrap_or(position);
        if index >= names.len() {
            continue;
        }
        let floats = p.get("floatProperties").unwrap_or(&Value::Null);
        let vectors = p.get("vectorProperties").unwrap_or(&Value::Null);
        let mut m = MToon::default();
        if let Some(c) = color3(vectors, "_ShadeColor") {
            m.shade = linear(c);
        }
        m.shading_shift = number(floats, "_ShadeShift")
            .unwrap_or(0.0)
            .clamp(-1.0, 1.0);
        m.shading_toony = number(floats, "_ShadeToony").unwrap_or(0.9).clamp(0.0, 1.0);
        if let Some(c) = color3(vectors, "_RimColor") {
            m.rim_color = linear(c);
        }
        m.rim_fresnel_power = number(floats, "_RimFresnelPower")
            .unwrap_or(1.0)
            .clamp(0.0, 100.0);
        m.rim_lift = number(floats, "_RimLift").unwrap_or(0.0).clamp(-1.0, 1.0);
        // _OutlineWidth is in centimetres (world) or percent of the screen (screen).
        let width = number(floats, "_OutlineWidth")
            .unwrap_or(0.0)
            .clamp(0.0, 100.0)
            * 0.01;
        m.outline = match number(floats, "_OutlineWidthMode").map(|f| f.round() as i32) {
            Some(1) if width > 0.0 => OutlineMode::World(width),
            Some(2) if width > 0.0 => OutlineMode::Screen(width),
            _ => OutlineMode::None,
        };
        if let Some(c) = color3(vectors, "_OutlineColor") {
            m.outline_color = linear(c);
        }
        let textures = p.get("textureProperties");
        // VRM 0.x's textureProperties hold a glTF texture index.
        m.matcap_texture = (textures.and_then(|t| t.get("_SphereAdd")))
            .and_then(Value::as_u64)
            .and_then(|i| usize::try_from(i).ok());
        let scrolls = ["_UvAnimScrollX", "_UvAnimScrollY", "_UvAnimRotation"];
        if scrolls
            .iter()
            .any(|k| number(floats, k).is_some_and(|s| s != 0.0))
        {
            m.ignored.push("UV animation");
        }
        out.insert(index, m);
    }
    out
}
