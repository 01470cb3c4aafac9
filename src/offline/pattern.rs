//! Output names of an offline render: `out/frame-{frame:04}.png`, `out/{view}.png`. `{frame}` is
//! the frame number (from 0; `{frame:04}` pads it with zeros to 4 digits), `{view}` the view's
//! name. `-` is standard output; a name ending in `.mp4`, `.webm` or `.gif` is one video file.

use std::path::PathBuf;

/// Where an offline render's images go.
#[derive(Debug, Clone, PartialEq)]
pub enum Destination {
    /// Files named by a pattern.
    Files(Pattern),
    /// Standard output, one image after another.
    Stdout,
    /// One video file, every frame in it (see `video`).
    Video(PathBuf, super::video::Container),
}

impl Destination {
    /// What `-o text` names.
    pub fn parse(text: &str) -> Result<Destination, String> {
        if text == "-" {
            return Ok(Destination::Stdout);
        }
        let pattern = Pattern::parse(text)?;
        let path = PathBuf::from(text);
        match super::video::Container::of(&path) {
            Some(_) if pattern.has_frame() || pattern.has_view() => Err(format!(
                "`{text}`: a video is one file, so its name has no {{frame}} or {{view}}"
            )),
            Some(container) => Ok(Destination::Video(path, container)),
            None => Ok(Destination::Files(pattern)),
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Pattern {
    parts: Vec<Part>,
}

#[derive(Debug, Clone, PartialEq)]
enum Part {
    Text(String),
    /// `{frame}` / `{frame:0N}`: zero-padded to this many digits.
    Frame(usize),
    View,
}

impl Pattern {
    /// Parses `text`; an unknown or unclosed `{...}` is an error naming it.
    pub fn parse(text: &str) -> Result<Pattern, String> {
        let mut parts = Vec::new();
        let mut rest = text;
        while let Some(open) = rest.find('{') {
            if open > 0 {
                parts.push(Part::Text(rest[..open].to_string()));
            }
            let Some(close) = rest[open..].find('}') else {
                return Err(format!("`{text}`: a `{{` without its `}}`"));
            };
            let field = &rest[open + 1..open + close];
            parts.push(match field {
                "frame" => Part::Frame(0),
                "view" => Part::View,
                f => match f.strip_prefix("frame:") {
                    Some(width) if width.starts_with('0') || width.len() == 1 => {
                        let digits = width.parse::<usize>().ok().filter(|d| (1..=9).contains(d));
                        Part::Frame(digits.ok_or_else(|| {
                            format!("`{text}`: `{{{f}}}` pads to 1..9 digits, as in {{frame:04}}")
                        })?)
                    }
                    _ => {
                        return Err(format!(
                            "`{text}`: unknown field `{{{f}}}` (there are {{frame}}, {{frame:04}} and {{view}})"
                        ));
                    }
                },
            });
            rest = &rest[open + close + 1..];
        }
        if !rest.is_empty() {
            parts.push(Part::Text(rest.to_string()));
        }
        Ok(Pattern { parts })
    }

    pub fn has_frame(&self) -> bool {
        self.parts.iter().any(|p| matches!(p, Part::Frame(_)))
    }

    pub fn has_view(&self) -> bool {
        self.parts.contains(&Part::View)
    }

    /// The path of `frame` in `view`.
    pub fn path(&self, frame: u32, view: &str) -> PathBuf {
        let mut out = String::new();
        for part in &self.parts {
            match part {
                Part::Text(t) => out.push_str(t),
                Part::Frame(width) => out.push_str(&format!("{frame:0width$}")),
                Part::View => out.push_str(view),
            }
        }
        PathBuf::from(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_expand_and_mistakes_are_named() {
        let p = Pattern::parse("out/frame-{frame:04}-{view}.png").unwrap();
        assert!(p.has_frame() && p.has_view());
        assert_eq!(
            p.path(7, "edges"),
            PathBuf::from("out/frame-0007-edges.png")
        );
        let plain = Pattern::parse("a-{frame}.png").unwrap();
        assert_eq!(plain.path(12, "final"), PathBuf::from("a-12.png"));
        assert!(!Pattern::parse("still.png").unwrap().has_frame());
        assert!(
            Pattern::parse("x-{frames}.png")
                .unwrap_err()
                .contains("{frames}")
        );
        assert!(
            Pattern::parse("x-{frame.png")
                .unwrap_err()
                .contains("without")
        );
        assert!(Pattern::parse("x-{frame:4x}.png").is_err());
        assert!(matches!(
            Destination::parse("spin.MP4"),
            Ok(Destination::Video(_, super::super::video::Container::Mp4))
        ));
        assert!(Destination::parse("spin-{frame}.gif").is_err());
        assert!(matches!(
            Destination::parse("a.png"),
            Ok(Destination::Files(_))
        ));
    }
}
