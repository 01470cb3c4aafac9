//! Light and shadow linking (Blender's light linking, Goo Engine's light groups): a light's
//! `lights_only` names the objects it lights, its `shadows_only` those its shadow falls on, each
//! by an object's name or one of its `groups` (empty: every object). An object a light does not
//! light is invisible to that light altogether: no contribution, no shadow cast into its map, none
//! received from it.

use super::{Lights, Object};

/// For one object, bit i of each of [directional, point, spot]: light i lights it (`lit`), and
/// light i's shadow falls on it (`shadowed`; only where `lit`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Links {
    pub lit: [u32; 3],
    pub shadowed: [u32; 3],
}

impl Links {
    /// Whether light `index` of `kind` (0 directional, 1 point, 2 spot) lights the object.
    pub fn lights(&self, kind: usize, index: usize) -> bool {
        index < 32 && self.lit[kind] & (1 << index) != 0
    }
}

/// Whether a link list takes `object`: empty takes every object, else its name or a group.
fn takes(list: &[String], object: &Object) -> bool {
    list.is_empty()
        || (list.iter()).any(|n| *n == object.name || object.groups.iter().any(|g| g == n))
}

/// Which of `lights` light `object`, and whose shadows fall on it.
pub fn links(lights: &Lights, object: &Object) -> Links {
    let mut out = Links {
        lit: [0; 3],
        shadowed: [0; 3],
    };
    let kinds: [Vec<(&[String], &[String])>; 3] = [
        (lights.directional.iter())
            .map(|l| (&l.lights_only[..], &l.shadows_only[..]))
            .collect(),
        (lights.point.iter())
            .map(|l| (&l.lights_only[..], &l.shadows_only[..]))
            .collect(),
        (lights.spot.iter())
            .map(|l| (&l.lights_only[..], &l.shadows_only[..]))
            .collect(),
    ];
    for (kind, list) in kinds.iter().enumerate() {
        for (i, (lit, shadowed)) in list.iter().enumerate().take(32) {
            let lights_it = takes(lit, object);
            out.lit[kind] |= (lights_it as u32) << i;
            out.shadowed[kind] |= ((lights_it && takes(shadowed, object)) as u32) << i;
        }
    }
    out
}

/// The names in the lights' link lists that name no object and no group: each a warning (a typo
/// would otherwise leave a light lighting nothing, silently).
pub fn unknown_names<'a>(
    lights: &'a Lights,
    objects: &[Object],
) -> Vec<(&'static str, usize, &'a str)> {
    let known = |n: &str| (objects.iter()).any(|o| o.name == n || o.groups.iter().any(|g| g == n));
    let mut out = Vec::new();
    let mut check = |kind: &'static str, i: usize, lists: [&'a [String]; 2]| {
        for n in lists.into_iter().flatten() {
            if !known(n) {
                out.push((kind, i, n.as_str()));
            }
        }
    };
    for (i, l) in lights.directional.iter().enumerate() {
        check("directional", i, [&l.lights_only, &l.shadows_only]);
    }
    for (i, l) in lights.point.iter().enumerate() {
        check("point", i, [&l.lights_only, &l.shadows_only]);
    }
    for (i, l) in lights.spot.iter().enumerate() {
        check("spot", i, [&l.lights_only, &l.shadows_only]);
    }
    out
}
