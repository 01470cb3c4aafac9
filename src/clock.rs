//! Scene time: what `frame.depth_range.z` carries to shaders. Play, pause, step and speed; only
//! these move it — reloading a shader, a scene or an asset never does, so a paused frame stays
//! exactly where it was while the look is edited.

use std::time::Instant;

#[derive(Debug, Clone)]
pub struct Clock {
    seconds: f64,
    pub speed: f64,
    paused: bool,
    last: Option<Instant>,
}

impl Default for Clock {
    fn default() -> Self {
        Clock {
            seconds: 0.0,
            speed: 1.0,
            paused: false,
            last: None,
        }
    }
}

impl Clock {
    pub fn paused_at(seconds: f64) -> Clock {
        Clock {
            seconds,
            paused: true,
            ..Default::default()
        }
    }

    /// Advances by the wall time since the last tick (times speed), unless paused.
    pub fn tick(&mut self) -> f32 {
        let now = Instant::now();
        if let Some(last) = self.last
            && !self.paused
        {
            self.seconds += now.duration_since(last).as_secs_f64() * self.speed;
        }
        self.last = Some(now);
        self.seconds as f32
    }

    pub fn seconds(&self) -> f32 {
        self.seconds as f32
    }
    pub fn is_paused(&self) -> bool {
        self.paused
    }
    pub fn pause(&mut self) {
        self.paused = true;
    }
    pub fn play(&mut self) {
        self.paused = false;
        self.last = Some(Instant::now());
    }
    /// One step of `dt` seconds (for stepping while paused, or a fixed-step sequence).
    pub fn step(&mut self, dt: f64) {
        self.seconds += dt;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_paused_clock_does_not_move_until_stepped() {
        let mut clock = Clock::paused_at(1.5);
        clock.tick();
        std::thread::sleep(std::time::Duration::from_millis(5));
        assert_eq!(clock.tick(), 1.5);
        clock.step(0.25);
        assert_eq!(clock.seconds(), 1.75);
        clock.play();
        std::thread::sleep(std::time::Duration::from_millis(5));
        assert!(clock.tick() > 1.75);
    }
}
