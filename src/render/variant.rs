//! Which optional features of the toon shader a shade pipeline keeps (shadows, PCF, point and
//! spot shadows, feather, rim, hatching, MatCap,
//! face shadow): the key of the scene pass's pipeline variants. Its own
//! file because both the scene pass (which compiles a pipeline per variant) and the scene on the
//! GPU (which says which variant each object needs) use it.

use std::collections::BTreeSet;

use crate::shader::Compiled;

/// Which of the toon shader's optional features a shade pipeline keeps (its `override` constants).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct Variant {
    pub shadows: bool,
    pub pcf: bool,
    /// The object is within reach of a shadowed point / spot light.
    pub point: bool,
    pub spot: bool,
    pub feather: bool,
    pub rim: bool,
    pub hatching: bool,
    pub matcap: bool,
    pub face_shadow: bool,
}

impl Variant {
    /// The constants to set: those of `shader`'s overrides that it declares (a project's older
    /// toon shader may declare none: it then draws as it always did).
    pub(crate) fn constants(self, shader: &Compiled) -> Vec<(&'static str, f64)> {
        let declared: BTreeSet<&str> = (shader.module.overrides.iter())
            .filter_map(|(_, o)| o.name.as_deref())
            .collect();
        [
            ("SHADOWS", self.shadows),
            ("PCF", self.pcf),
            ("POINT_SHADOWS", self.point),
            ("SPOT_SHADOWS", self.spot),
            ("FEATHER", self.feather),
            ("RIM", self.rim),
            ("HATCHING", self.hatching),
            ("MATCAP", self.matcap),
            ("FACE_SHADOW", self.face_shadow),
        ]
        .into_iter()
        .filter(|(name, _)| declared.contains(name))
        .map(|(name, on)| (name, on as u8 as f64))
        .collect()
    }
}
