//! `toonbox inspect`: the pixel inspector's breakdown of one pixel as JSON, for scripts and tests.
//! The terms come from the toon shader itself (`Renderer::probe`); this module only names them.
//! The schema is in the README ("Inspecting a pixel"). Also the ramp painter's band mask: which
//! pixels' ramp coordinate falls in a band.

use serde_json::{Value, json};

use crate::render::probe::{PROBE_LIGHTS, Probed};
use crate::scene::Scene;
use crate::scene::ramp::Stop;
use crate::shader::passes::Stage;

/// The name a traced stage has in the report.
pub fn stage_name(stage: Stage) -> &'static str {
    match stage {
        Stage::Scene => "scene",
        Stage::Outline => "inverted hulls",
        Stage::Sky => "sky",
        Stage::Overlay => "overlays",
        Stage::Shadow => "shadow maps",
        Stage::Post => "post",
        Stage::Present => "present",
    }
}

/// The breakdown of `probed` (a pixel of a `size` frame of `scene`).
pub fn report(scene: &Scene, probed: &Probed, size: (u32, u32)) -> Value {
    let (data, trace, pixel) = (&probed.data, &probed.trace, probed.pixel);
    let v3 = |v: [f32; 4]| json!([v[0], v[1], v[2]]);
    let hit = data.pixel[2] == 1;
    let stages: Vec<Value> = (trace.stages.iter())
        .map(|(stage, color)| json!({"stage": stage_name(*stage), "color": color}))
        .collect();
    let post: Vec<Value> = (trace.post.iter())
        .map(|p| {
            json!({
                "node": p.node,
                "shader": p.shader,
                "reads_geometry": p.outline,
                "before": p.before,
                "after": p.after,
            })
        })
        .collect();
    let mut out = json!({
        "pixel": [pixel.0, pixel.1],
        "size": [size.0, size.1],
        "hit": hit,
        "final": trace.final_color,
        "stages": stages,
        "post": post,
        "outlines": trace.outlines(),
    });
    if !hit {
        return out;
    }
    let object = scene.objects.get((data.pixel[3] as usize).wrapping_sub(1));
    let material = object.and_then(|o| scene.materials.get(&o.material).map(|m| (o, m)));
    let ramp = material.and_then(|(_, m)| scene.ramps.get(&m.ramp));
    let band = |u: f32| ramp.map(|r| band_of(&r.stops, u));
    let kinds = [("directional", 0), ("point", 8), ("spot", 24)];
    // Which lights light the object (linking): one that does not gives it nothing.
    let links = object.map(|o| crate::scene::linking::links(&scene.lights, o));
    let mut lights = Vec::new();
    let mut specular = [0.0f32; 3];
    for (k, (kind, first)) in kinds.iter().enumerate() {
        let count = (data.counts[k] as usize).min(PROBE_LIGHTS[k]);
        for i in 0..count {
            let t = &data.lights[first + i];
            let contribution = [0, 1, 2].map(|c| t.diffuse[c] + t.specular[c]);
            for (sum, s) in specular.iter_mut().zip(t.specular) {
                *sum += s;
            }
            lights.push(json!({
                "type": kind,
                "index": i,
                "linked": links.is_none_or(|l| l.lights(k, i)),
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
    // The face shadow for the first directional light, where the material has one.
    let face = (data.face[3] > 0.5).then(|| {
        json!({
            "threshold_deg": data.face[0] * 180.0,
            "light_angle_deg": data.face[1],
            "mirrored": data.face[2] > 0.5,
            "lit": data.face[1] <= data.face[0] * 180.0,
        })
    });
    let fields = json!({
        "face_shadow": face,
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
        "specular": specular,
        "rim": v3(data.rim),
        "lit": v3(data.lit),
    });
    if let (Value::Object(out), Value::Object(fields)) = (&mut out, fields) {
        out.extend(fields);
    }
    out
}

/// The band of a ramp with `stops` that coordinate `u` falls in: band i runs from stop i to stop
/// i + 1 (band 0 from 0, the last to 1).
pub fn band_of(stops: &[Stop], u: f32) -> usize {
    (stops.iter())
        .filter(|s| s.at <= u)
        .count()
        .saturating_sub(1)
}

/// Band `band`'s range of coordinates [from, to) (the last band's `to` is 1 and includes it).
pub fn band_range(stops: &[Stop], band: usize) -> (f32, f32) {
    let mut at: Vec<f32> = stops.iter().map(|s| s.at).collect();
    at.sort_by(f32::total_cmp);
    let from = if band == 0 {
        0.0
    } else {
        at.get(band).copied().unwrap_or(1.0)
    };
    let to = at.get(band + 1).copied().unwrap_or(1.0);
    (from, to)
}

/// The ramp coordinate a `ramp-coords` frame holds in one channel: the view writes the coordinate
/// c as the linear colour c^2.2 into an sRGB target.
pub fn ramp_coordinate(byte: u8) -> f32 {
    crate::color::srgb_to_linear(byte as f32 / 255.0).powf(1.0 / 2.2)
}

/// The band mask: for each pixel of a `ramp-coords` frame (`coords`, with each pixel's object id
/// in `ids`), whether it is on an object whose material uses `ramp` and its coordinate for light
/// type `kind` (0 directional, 1 point, 2 spot: the view's first light of each) lies in
/// [from, to) (to 1 included when `to` is 1).
pub fn band_mask(
    scene: &Scene,
    coords: &image::RgbaImage,
    ids: &[u32],
    ramp: &str,
    kind: usize,
    (from, to): (f32, f32),
) -> Vec<bool> {
    let uses: Vec<bool> = (scene.objects.iter())
        .map(|o| {
            scene
                .materials
                .get(&o.material)
                .is_some_and(|m| m.ramp == ramp)
        })
        .collect();
    (coords.pixels().zip(ids))
        .map(|(p, &id)| {
            let on = (id as usize)
                .checked_sub(1)
                .and_then(|i| uses.get(i).copied());
            let u = ramp_coordinate(p.0[kind.min(2)]);
            on == Some(true) && u >= from && (u < to || (to >= 1.0 && u <= 1.0))
        })
        .collect()
}
