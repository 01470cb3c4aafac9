//! `toonbox info --memory`: one frame of a scene, then what its renderer holds on the GPU, by
//! kind (the table `toonbox bench` prints too), and the process's peak RSS.

use std::fmt::Write;

use super::peak_rss_mb;
use crate::document::SceneSource;
use crate::error::HostError;

/// `toonbox info --memory`: one frame of the scene at `size`, then what its renderer holds on
/// the GPU, by kind, and the process's peak RSS.
pub fn report(source: &SceneSource, size: (u32, u32)) -> Result<String, HostError> {
    let (_doc, gpu, _camera, renderer) = super::first_frame(source, size)?;
    let name = source
        .scene
        .as_ref()
        .map_or("islands (built-in)".to_string(), |p| {
            p.display().to_string()
        });
    let mut out = format!(
        "{name} at {}x{} on {}\n\n",
        size.0,
        size.1,
        gpu.describe().lines().next().unwrap_or("")
    );
    out.push_str(&renderer.memory().table());
    if let Some(mb) = peak_rss_mb() {
        let _ = write!(
            out,
            "\npeak RSS: {mb:.0} MB (the process: the GPU memory above, the driver, the scene on the CPU)"
        );
    }
    Ok(out)
}
