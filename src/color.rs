//! sRGB and linear light: the transfer functions every conversion between 8-bit images (PNG, the
//! frame's sRGB targets) and linear values (lighting, HDR and EXR, supersampling) goes through.

pub fn srgb_to_linear(s: f32) -> f32 {
    if s <= 0.04045 {
        s / 12.92
    } else {
        ((s + 0.055) / 1.055).powf(2.4)
    }
}

/// Linear light (clamped to 0..1; not a number: 0) encoded as sRGB, 0..1.
pub fn linear_to_srgb(l: f32) -> f32 {
    let l = if l.is_nan() { 0.0 } else { l.clamp(0.0, 1.0) };
    if l <= 0.0031308 {
        l * 12.92
    } else {
        1.055 * l.powf(1.0 / 2.4) - 0.055
    }
}

/// A linear RGBA pixel as sRGB RGBA8.
pub fn srgb8_pixel(p: [f32; 4]) -> [u8; 4] {
    let e = |l: f32| (linear_to_srgb(l) * 255.0).round() as u8;
    let a = if p[3].is_nan() {
        1.0
    } else {
        p[3].clamp(0.0, 1.0)
    };
    [e(p[0]), e(p[1]), e(p[2]), (a * 255.0).round() as u8]
}
