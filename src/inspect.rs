//! `toonbox inspect`: the pixel inspector's breakdown of one pixel as JSON, for scripts and tests.
//! The terms come from the toon shader itself (`Renderer::probe`); this module only names them.
//! The schema is in the README ("Inspecting a pixel").

use serde_json::{Value, json};

use crate::render::probe::{PROBE_LIGHTS, ProbeData};
use crate::scene::Scene;

/// The breakdown of `data` (probed at `pixel` of a `size` frame of `scene`), and the finished
/// frame's pixel there (sRGB RGBA8).
pub fn report(
    scene: &Scene,
    data: &ProbeData,
    final_color: [u8; 4],
    pixel: (u32, u32),
    size: (u32, u32),
) -> Value {
    let v3 = |v: [f32; 4]| json!([v[0], v[1], v[2]]);
    let hit = data.pixel[2] == 1;
    let mut out = json!({
        "pixel": [pixel.0, pixel.1],
        "size": [size.0, size.1],
        "hit": hit,
        "final": final_color,
    });
    if !hit {
        return out;
    }
    let object = scene.objects.get((data.pixel[3] as usize).wrapping_sub(1));
    let material = object.and_then(|o| scene.materials.get(&o.material).map(|m| (o, m)));
    let ramp = material.and_then(|(_, m)| scene.ramps.get(&m.ramp));
    let band = |u: f32| {
        ramp.map(|r| {
            let stops = &r.stops;
            (stops.iter())
                .filter(|s| s.at <= u)
                .count()
                .saturating_sub(1)
        })
    };
    let kinds = [("directional", 0), ("point", 8), ("spot", 24)];
    let mut lights = Vec::new();
    for (k, (kind, first)) in kinds.iter().enumerate() {
        let count = (data.counts[k] as usize).min(PROBE_LIGHTS[k]);
        for i in 0..count {
            let t = &data.lights[first + i];
            let contribution = [0, 1, 2].map(|c| t.diffuse[c] + t.specular[c]);
            lights.push(json!({
                "type": kind,
                "index": i,
                "n_dot_l": t.geometry[0],
                "r_dot_v": t.geometry[1],
                "attenuation": t.geometry[2],
                "spot": t.geometry[3],
                "shadow": t.coords[0],
                "u": t.coords[1],
                "specular_u": t.coords[2],
                "v": t.coords[3],
                "band": band(t.coords[1]),
                "ramp_value": v3(t.ramp),
                "diffuse": v3(t.diffuse),
                "specular": v3(t.specular),
                "contribution": contribution,
            }));
        }
    }
    let fields = json!({
        "object": object.map(|o| o.name.clone()),
        "mesh": object.map(|o| o.mesh.clone()),
        "material": object.map(|o| o.material.clone()),
        "ramp": material.map(|(_, m)| m.ramp.clone()),
        "position": v3(data.position),
        "depth": data.position[3],
        "geometric_normal": v3(data.geometric_normal),
        "mapped_normal": v3(data.mapped_normal),
        "albedo": v3(data.albedo),
        "lights": lights,
        "ambient": v3(data.ambient),
        "rim": v3(data.rim),
        "lit": v3(data.lit),
    });
    if let (Value::Object(out), Value::Object(fields)) = (&mut out, fields) {
        out.extend(fields);
    }
    out
}
