//! Interactive resolution: while the camera moves or a slider drags, and the last full-resolution
//! frame took over 50 ms, the viewport renders at 1/2 (over 200 ms: 1/4) of its pixels and egui
//! upsamples; the first frame after the interaction renders at full resolution again.

/// A full frame slower than this renders at a lower resolution while interacting.
const HALF_OVER_MS: f32 = 50.0;
/// ... and slower than this, at a quarter.
const QUARTER_OVER_MS: f32 = 200.0;

pub struct InteractiveScale {
    /// The frame panel's toggle.
    pub enabled: bool,
    /// What the last full-resolution frame rendered during an interaction took (render and GPU).
    full_ms: Option<f32>,
    /// The divisor of the frame now shown (1: full resolution).
    pub scale: u32,
    /// The last frame was part of an interaction.
    interacting: bool,
}

impl Default for InteractiveScale {
    fn default() -> Self {
        InteractiveScale {
            enabled: true,
            full_ms: None,
            scale: 1,
            interacting: false,
        }
    }
}

impl InteractiveScale {
    /// The divisor for this frame.
    pub fn choose(&mut self, interacting: bool) -> u32 {
        // Each interaction measures its own first frame at full resolution: a slider on the last
        // post pass is cheap where an orbit is not.
        if interacting && !self.interacting {
            self.full_ms = None;
        }
        self.interacting = interacting;
        self.scale = match self.full_ms {
            _ if !self.enabled || !interacting => 1,
            Some(ms) if ms > QUARTER_OVER_MS => 4,
            Some(ms) if ms > HALF_OVER_MS => 2,
            _ => 1,
        };
        self.scale
    }

    /// A full-resolution frame, rendered while interacting, took `ms`.
    pub fn measured_full(&mut self, ms: f32) {
        self.full_ms = Some(ms);
    }

    /// The frame panel's readout ("rendering at 50%"), short so that it never widens the panel.
    pub fn readout(&self) -> String {
        format!("rendering at {}%", 100 / self.scale.max(1))
    }

    /// What the last full frame of an interaction took, once measured.
    pub fn full_frame_ms(&self) -> Option<f32> {
        self.full_ms
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slow_frames_scale_down_only_while_interacting() {
        let mut s = InteractiveScale::default();
        assert_eq!(s.choose(true), 1, "nothing measured yet");
        s.measured_full(80.0);
        assert_eq!(s.choose(true), 2);
        assert_eq!(
            s.choose(false),
            1,
            "full resolution once the interaction ends"
        );
        assert_eq!(
            s.choose(true),
            1,
            "a new interaction measures its own first frame"
        );
        s.measured_full(250.0);
        assert_eq!(s.choose(true), 4);
        s.enabled = false;
        assert_eq!(s.choose(true), 1);
        s.enabled = true;
        s.measured_full(20.0);
        assert_eq!(s.choose(true), 1, "fast frames stay at full resolution");
        s.measured_full(60.0);
        assert_eq!(s.choose(true), 2);
    }
}
