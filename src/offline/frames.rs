//! Which frames a run renders, the way render-farm managers hand them out: `--frames N` (frames
//! 0 to N−1), ranges and lists with steps (`0-239`, `1-3,5,7-20:2`), and `--chunk I/N`, part I
//! (0-based) of the set cut into N contiguous parts as even as they go — so an array job passes
//! its task index and count and nothing else. Frame numbers are absolute: frame f is at f / fps
//! seconds and is written under its own number, whichever process renders it.

/// The most frames one set may hold.
pub const MAX_FRAMES: u64 = 10_000_000;

/// Frame numbers, ascending, each once.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FrameSet(Vec<u32>);

/// Part `index` of `count` (`--chunk I/N`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Chunk {
    pub index: u32,
    pub count: u32,
}

fn number(text: &str, what: &str, whole: &str) -> Result<u32, String> {
    text.trim().parse::<u32>().map_err(|_| {
        format!(
            "`{whole}`: `{text}` is not a frame number (expected {what}, a whole number from 0)"
        )
    })
}

impl FrameSet {
    /// `N` (0 to N−1), or comma-separated items: `F`, `A-B` (both ends included) or `A-B:S`
    /// (every S-th from A). Refused: an empty set, an end before its start, a missing end, a step
    /// of 0, what is not a number, more than `MAX_FRAMES` frames.
    pub fn parse(text: &str) -> Result<FrameSet, String> {
        let whole = text.trim();
        if whole.is_empty() {
            return Err(
                "--frames: the set is empty (expected N, or ranges like 0-239 or 1-3,5,7-20:2)"
                    .into(),
            );
        }
        // A lone number is a count, as `--frames 48` always was.
        if !whole.contains(['-', ',', ':']) {
            let n = number(whole, "a frame count", whole)?;
            if n == 0 {
                return Err(format!("`{whole}`: a sequence of 0 frames is empty"));
            }
            return Ok(FrameSet((0..n).collect()));
        }
        let mut items: Vec<(u32, u32, u32)> = Vec::new();
        let mut total: u64 = 0;
        for item in whole.split(',') {
            let item = item.trim();
            if item.is_empty() {
                return Err(format!("`{whole}`: an empty item between commas"));
            }
            let (range, step) = match item.split_once(':') {
                Some((range, step)) => (range, number(step, "a step", whole)?),
                None => (item, 1),
            };
            if step == 0 {
                return Err(format!(
                    "`{whole}`: `{item}` has a step of 0 (expected 1 or more)"
                ));
            }
            let (start, end) = match range.split_once('-') {
                Some((a, b)) if b.trim().is_empty() => {
                    return Err(format!(
                        "`{whole}`: `{item}` has no end (expected {a}-LAST)"
                    ));
                }
                Some((a, b)) => (
                    number(a, "a range's start", whole)?,
                    number(b, "a range's end", whole)?,
                ),
                None if step != 1 => {
                    return Err(format!(
                        "`{whole}`: a step needs a range (`A-B:{step}`), not `{item}`"
                    ));
                }
                None => {
                    let f = number(range, "a frame", whole)?;
                    (f, f)
                }
            };
            if end < start {
                return Err(format!("`{whole}`: `{item}` ends before it starts"));
            }
            total += (end - start) as u64 / step as u64 + 1;
            if total > MAX_FRAMES {
                return Err(format!("`{whole}`: more than {MAX_FRAMES} frames"));
            }
            items.push((start, end, step));
        }
        let mut frames: Vec<u32> = (items.iter())
            .flat_map(|&(start, end, step)| (start..=end).step_by(step as usize))
            .collect();
        frames.sort_unstable();
        frames.dedup();
        Ok(FrameSet(frames))
    }

    /// The frames, ascending.
    pub fn frames(&self) -> &[u32] {
        &self.0
    }

    pub fn len(&self) -> usize {
        self.0.len()
    }

    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// The frame after the last (what a turntable's turn is spread over: `--frames N` turns the
    /// camera over N frames, whichever part of them a process renders).
    pub fn end(&self) -> u32 {
        self.0.last().map_or(1, |&f| f.saturating_add(1))
    }

    /// Part `chunk.index` of the set cut into `chunk.count` contiguous parts as even as they go
    /// (the first parts one frame longer when they do not divide); may be empty.
    pub fn chunk(&self, chunk: Chunk) -> FrameSet {
        let (len, i, n) = (
            self.0.len() as u64,
            chunk.index as u64,
            chunk.count.max(1) as u64,
        );
        let (from, to) = ((i * len / n) as usize, ((i + 1) * len / n) as usize);
        FrameSet(self.0.get(from..to).map_or_else(Vec::new, <[u32]>::to_vec))
    }
}

impl Chunk {
    /// `I/N`: part I (0-based) of N.
    pub fn parse(text: &str) -> Result<Chunk, String> {
        let bad =
            |why: &str| format!("--chunk `{text}`: {why} (expected I/N, 0 <= I < N, e.g. 0/4)");
        let (i, n) = text.trim().split_once('/').ok_or_else(|| bad("no `/`"))?;
        let index: u32 = i
            .trim()
            .parse()
            .map_err(|_| bad("the part is not a whole number from 0"))?;
        let count: u32 = n
            .trim()
            .parse()
            .map_err(|_| bad("the count is not a whole number"))?;
        if count == 0 {
            return Err(bad("a set cannot be cut into 0 parts"));
        }
        if index >= count {
            return Err(bad(&format!(
                "part {index} of {count} does not exist: the last is {}",
                count - 1
            )));
        }
        Ok(Chunk { index, count })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sets_parse_as_farm_managers_write_them() {
        assert_eq!(FrameSet::parse("3").unwrap().frames(), [0, 1, 2]);
        assert_eq!(
            FrameSet::parse("1-3,5,7-20:2").unwrap().frames(),
            [1, 2, 3, 5, 7, 9, 11, 13, 15, 17, 19]
        );
        assert_eq!(FrameSet::parse("5,1-2,2").unwrap().frames(), [1, 2, 5]);
        assert_eq!(FrameSet::parse("0-239").unwrap().len(), 240);
        for bad in [
            "5-1",
            "1-",
            "1-3:0",
            "a-b",
            "",
            "0",
            "0-10000000",
            "1,,2",
            "4:2",
        ] {
            assert!(FrameSet::parse(bad).is_err(), "{bad} parsed");
        }
        assert!(FrameSet::parse("1-3:0").unwrap_err().contains("step of 0"));
    }

    #[test]
    fn chunks_cut_the_set_into_contiguous_parts_as_even_as_they_go() {
        let set = FrameSet::parse("0-9").unwrap();
        let parts: Vec<Vec<u32>> = (0..4)
            .map(|i| set.chunk(Chunk { index: i, count: 4 }).frames().to_vec())
            .collect();
        assert_eq!(
            parts,
            [vec![0, 1], vec![2, 3, 4], vec![5, 6], vec![7, 8, 9]]
        );
        let all: Vec<u32> = parts.concat();
        assert_eq!(all, set.frames());
        // More parts than frames: some parts are empty, none is lost.
        let small = FrameSet::parse("2").unwrap();
        let sizes: Vec<usize> = (0..3)
            .map(|i| small.chunk(Chunk { index: i, count: 3 }).len())
            .collect();
        assert_eq!(sizes, [0, 1, 1]);
        for bad in ["4/4", "0/0", "-1/2", "1", "a/2"] {
            assert!(Chunk::parse(bad).is_err(), "{bad} parsed");
        }
        assert_eq!(Chunk::parse("3/4").unwrap(), Chunk { index: 3, count: 4 });
    }
}
