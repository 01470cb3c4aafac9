//! Memory before work: what a render's frame needs (its size × supersampling × the bytes per
//! pixel of its targets, plus the image read back and encoded), against what this machine has
//! (available memory, and the address-space limit when one is set), decided before any GPU work.
//! A frame that cannot fit is refused with both figures; nothing ends in an allocation abort.
//! (On a software GPU the targets are host memory too, so both count against one pool.)

use crate::render::targets::frame_bytes_per_pixel;

fn gib(bytes: u64) -> String {
    format!("{:.1} GiB", bytes as f64 / (1u64 << 30) as f64)
}

/// What the render of one `size` frame supersampled `ssaa`× (colour target `color`; read back as
/// `readback_bytes` per output pixel) needs, in bytes.
pub fn frame_need(
    size: (u32, u32),
    ssaa: u32,
    color: wgpu::TextureFormat,
    readback_bytes: u64,
) -> u64 {
    let k = ssaa.max(1) as u64;
    let big = size.0 as u64 * k * size.1 as u64 * k;
    let out = size.0 as u64 * size.1 as u64;
    // The targets, then the image read back, its sRGB copy and its encoding.
    big * frame_bytes_per_pixel(color) + out * (readback_bytes + 4 + 4)
}

/// A `/proc` file's `key:` line, in kB, as bytes.
fn proc_kib(file: &str, key: &str) -> Option<u64> {
    let text = std::fs::read_to_string(file).ok()?;
    let line = text.lines().find(|l| l.starts_with(key))?;
    let kib: u64 = line[key.len()..]
        .trim()
        .trim_end_matches("kB")
        .trim()
        .parse()
        .ok()?;
    Some(kib * 1024)
}

/// What this process can still allocate, and what limits it: the memory available (Linux's
/// MemAvailable), or less under an address-space limit (`ulimit -v`). None where neither is known.
pub fn available() -> Option<(u64, &'static str)> {
    let memory = proc_kib("/proc/meminfo", "MemAvailable:").map(|b| (b, "available memory"));
    let limit = address_space_left().map(|b| (b, "address space left under its limit (ulimit -v)"));
    match (memory, limit) {
        (Some(m), Some(l)) => Some(if l.0 < m.0 { l } else { m }),
        (m, l) => m.or(l),
    }
}

#[cfg(unix)]
fn address_space_left() -> Option<u64> {
    let mut limit = libc::rlimit {
        rlim_cur: 0,
        rlim_max: 0,
    };
    // SAFETY: getrlimit writes into the struct it is given and reads nothing else.
    if unsafe { libc::getrlimit(libc::RLIMIT_AS, &mut limit) } != 0
        || limit.rlim_cur == libc::RLIM_INFINITY
    {
        return None;
    }
    let used = proc_kib("/proc/self/status", "VmSize:").unwrap_or(0);
    Some(limit.rlim_cur.saturating_sub(used))
}

#[cfg(not(unix))]
fn address_space_left() -> Option<u64> {
    None
}

/// Refuses a render needing `need` bytes (`what` says of what) when this machine has less
/// available, naming both.
pub fn check(need: u64, what: &str) -> Result<(), String> {
    match available() {
        Some((have, kind)) if need > have => Err(format!(
            "{what} needs about {} for its frame, and this machine has {} ({kind}): choose a \
             smaller --size or --ssaa",
            gib(need),
            gib(have)
        )),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_frame_needs_its_targets_times_the_supersampled_pixels() {
        let color = crate::render::targets::COLOR_FORMAT;
        let one = frame_need((1280, 720), 1, color, 4);
        let four = frame_need((1280, 720), 2, color, 4);
        assert!(four > 3 * one && four < 4 * one, "{one} {four}");
        // The largest size at the largest supersampling: far beyond any machine this runs on.
        let huge = frame_need((16384, 16384), 4, color, 16);
        assert!(check(huge, "this render").is_err_and(|e| e.contains("GiB")));
    }
}
