//! The built-in WGSL code editor: syntax highlighting, line numbers (lines are not wrapped, so the
//! numbers stay beside their lines), the debugger's values after their lines, red squiggles under the spans of
//! the file's diagnostics (their messages on hover), Ctrl+S writes the file atomically (live reload
//! takes it from there, exactly as for an external editor), and an external change to the open file
//! reloads it — unless there are unsaved edits, then it asks.

use std::path::Path;

use eframe::egui;

use super::actions::Action;
use super::panel::{Editor, Panel};
use crate::diagnostic::Diagnostic;
use crate::files::content_hash as hash;
use crate::shader::passes::{IMPORT_DIR, POST_DIR};

#[derive(Default)]
pub struct CodeEditor {
    /// The open file, project-relative.
    pub path: Option<String>,
    pub text: String,
    saved: String,
    disk_hash: u64,
    /// The line to show next (1-based), e.g. after clicking an overlay entry.
    pub cursor_line: Option<u32>,
    /// The file changed on disk while there were unsaved edits.
    pub conflict: bool,
    pub status: Option<String>,
    /// Size and modification time of the file when last read.
    disk_stamp: Option<(u64, Option<std::time::SystemTime>)>,
    /// The line the cursor was last placed on by `cursor_line` (for tests and the title).
    pub cursor_line_shown: Option<u32>,
    /// The text had keyboard focus in the last frame (Ctrl+S then saves the code).
    pub focused: bool,
    /// The debugger's values for this file, shown after their lines (set before each `ui`).
    pub annotations: Option<super::debugger::Annotations>,
}

const KEYWORDS: &[&str] = &[
    "fn",
    "let",
    "var",
    "const",
    "struct",
    "return",
    "if",
    "else",
    "for",
    "loop",
    "while",
    "break",
    "continue",
    "switch",
    "case",
    "default",
    "discard",
    "true",
    "false",
    "override",
    "alias",
    "enable",
    "#import",
    "#define_import_path",
];
const TYPES: &[&str] = &[
    "f32",
    "i32",
    "u32",
    "bool",
    "vec2",
    "vec3",
    "vec4",
    "mat2x2",
    "mat3x3",
    "mat4x4",
    "array",
    "sampler",
    "texture_2d",
    "texture_cube",
    "texture_depth_2d",
    "atomic",
    "ptr",
];

/// A highlighted layout of WGSL, with `squiggles` (char ranges) underlined in red.
pub fn highlight(
    text: &str,
    squiggles: &[std::ops::Range<usize>],
    font: egui::FontId,
) -> egui::text::LayoutJob {
    let mut job = egui::text::LayoutJob::default();
    let plain = egui::Color32::from_gray(220);
    let mut chars = text.char_indices().peekable();
    let mut char_index = 0usize;
    let push =
        |job: &mut egui::text::LayoutJob, s: &str, start_char: usize, color: egui::Color32| {
            // Split at squiggle boundaries so each piece gets one format.
            let count = s.chars().count();
            let mut pieces: Vec<(usize, usize, bool)> = Vec::new();
            let mut i = 0;
            while i < count {
                let inside = squiggles.iter().any(|r| r.contains(&(start_char + i)));
                let mut j = i + 1;
                while j < count && squiggles.iter().any(|r| r.contains(&(start_char + j))) == inside
                {
                    j += 1;
                }
                pieces.push((i, j, inside));
                i = j;
            }
            for (a, b, inside) in pieces {
                let byte_a: usize = s.chars().take(a).map(char::len_utf8).sum();
                let byte_b: usize = s.chars().take(b).map(char::len_utf8).sum();
                let mut format = egui::TextFormat {
                    font_id: font.clone(),
                    color,
                    ..Default::default()
                };
                if inside {
                    format.underline = egui::Stroke::new(2.0, egui::Color32::from_rgb(255, 70, 70));
                }
                job.append(&s[byte_a..byte_b], 0.0, format);
            }
        };
    while let Some(&(start, c)) = chars.peek() {
        let rest = &text[start..];
        let (len_bytes, color) = if rest.starts_with("//") {
            (
                rest.find('\n').unwrap_or(rest.len()),
                egui::Color32::from_rgb(120, 140, 120),
            )
        } else if c.is_ascii_digit() {
            (
                rest.find(|ch: char| !(ch.is_ascii_alphanumeric() || ch == '.' || ch == '_'))
                    .unwrap_or(rest.len()),
                egui::Color32::from_rgb(230, 170, 110),
            )
        } else if c.is_alphabetic() || c == '_' || c == '#' || c == '@' {
            let len = rest
                .char_indices()
                .skip(1)
                .find(|(_, ch)| !(ch.is_alphanumeric() || *ch == '_' || *ch == ':'))
                .map_or(rest.len(), |(i, _)| i);
            let word = &rest[..len];
            let color = if c == '@' {
                egui::Color32::from_rgb(200, 160, 240)
            } else if KEYWORDS.contains(&word) {
                egui::Color32::from_rgb(240, 120, 170)
            } else if TYPES.contains(&word) {
                egui::Color32::from_rgb(110, 200, 210)
            } else {
                plain
            };
            (len, color)
        } else {
            (c.len_utf8(), plain)
        };
        let piece = &text[start..start + len_bytes];
        push(&mut job, piece, char_index, color);
        char_index += piece.chars().count();
        for _ in 0..piece.chars().count() {
            chars.next();
        }
    }
    job
}

/// Char ranges of the diagnostics' spans in `text` (a whole line when a span is empty).
fn squiggles(text: &str, diagnostics: &[&Diagnostic]) -> Vec<std::ops::Range<usize>> {
    let line_starts: Vec<usize> = std::iter::once(0)
        .chain(
            text.char_indices()
                .filter(|(_, c)| *c == '\n')
                .map(|(i, _)| i + 1),
        )
        .collect();
    diagnostics
        .iter()
        .filter(|d| d.line > 0)
        .filter_map(|d| {
            let start_byte = *line_starts.get(d.line as usize - 1)?;
            let line_chars = text[..start_byte].chars().count();
            let start = line_chars + d.column.saturating_sub(1) as usize;
            Some(start..start + d.length.max(1) as usize)
        })
        .collect()
}

impl CodeEditor {
    /// Opens `path` (project-relative) under `root`, or the built-in copy; shows `line`.
    pub fn open(&mut self, root: Option<&Path>, path: &str, line: Option<u32>) {
        let project = root.map_or_else(crate::scene::Project::builtin, crate::scene::Project::at);
        let text = project
            .read(path)
            .map(|b| String::from_utf8_lossy(&b).to_string())
            .unwrap_or_default();
        self.disk_hash = hash(text.as_bytes());
        self.saved = text.clone();
        self.text = text;
        self.path = Some(path.to_string());
        self.cursor_line = line;
        self.conflict = false;
        self.status = None;
        self.disk_stamp = None;
    }

    pub fn is_dirty(&self) -> bool {
        self.text != self.saved
    }

    /// The open file was written with the text now in the editor (`Document::write_source`).
    pub fn mark_saved(&mut self) {
        self.saved = self.text.clone();
        self.disk_hash = hash(self.text.as_bytes());
        self.conflict = false;
    }

    /// Follows the file on disk: reloads when it changed and nothing is unsaved, else flags a conflict.
    /// Each frame costs a `stat`; the file is read only when its size or modification time moved.
    pub fn follow_disk(&mut self, root: Option<&Path>) {
        let (Some(root), Some(path)) = (root, &self.path) else {
            return;
        };
        let stamp = std::fs::metadata(root.join(path))
            .ok()
            .map(|m| (m.len(), m.modified().ok()));
        if stamp.is_some() && stamp == self.disk_stamp {
            return;
        }
        self.disk_stamp = stamp;
        let Ok(bytes) = crate::files::read(&root.join(path), crate::files::FileKind::of(path))
        else {
            return;
        };
        let h = hash(&bytes);
        if h == self.disk_hash {
            return;
        }
        self.disk_hash = h;
        let text = String::from_utf8_lossy(&bytes).to_string();
        if self.is_dirty() {
            self.conflict = true;
        } else {
            self.saved = text.clone();
            self.text = text;
        }
    }
}

impl Panel for CodeEditor {
    /// The file menu (the project's shaders), "Save file", the conflict question, and the text
    /// with line numbers and squiggles.
    fn ui(&mut self, ui: &mut egui::Ui, editor: &mut Editor<'_>) -> Vec<Action> {
        let mut actions = Vec::new();
        let root = editor.doc.project().root().map(Path::to_path_buf);
        let root = root.as_deref();
        let library = editor.doc.library();
        // Listed only while the file menu is open (it reads the project folder).
        let files = || {
            ["shaders/scene", POST_DIR, IMPORT_DIR, "shaders/debug"]
                .iter()
                .flat_map(|dir| library.list(dir))
                .collect::<Vec<_>>()
        };
        ui.horizontal(|ui| {
            let shown = self.path.clone().unwrap_or_else(|| "open a shader…".into());
            let mut chosen = None;
            egui::ComboBox::from_label("file")
                .selected_text(crate::text::terminal_safe(&shown).as_ref())
                .show_ui(ui, |ui| {
                    for f in &files() {
                        let name = crate::text::terminal_safe(f);
                        if ui
                            .selectable_label(self.path.as_deref() == Some(f), name.as_ref())
                            .clicked()
                        {
                            chosen = Some(f.clone());
                        }
                    }
                });
            if let Some(f) = chosen {
                self.open(root, &f, None);
            }
            if self.path.is_some()
                && ui
                    .button(if self.is_dirty() {
                        "Save file*"
                    } else {
                        "Save file"
                    })
                    .clicked()
            {
                actions.push(Action::SaveCode);
            }
            if let Some(s) = &self.status {
                ui.label(s);
            }
        });
        if self.path.is_none() {
            return actions;
        }
        self.follow_disk(root);
        if self.conflict {
            ui.horizontal(|ui| {
                ui.colored_label(
                    egui::Color32::from_rgb(255, 190, 90),
                    "the file changed on disk while you have unsaved edits",
                );
                if ui.button("Reload from disk").clicked() {
                    let path = self.path.clone().unwrap_or_default();
                    self.open(root, &path, None);
                }
                if ui.button("Keep my edits").clicked() {
                    self.conflict = false;
                }
            });
        }
        let mine: Vec<&Diagnostic> = (editor.doc.problems.all().into_iter())
            .filter(|d| Some(d.path.as_str()) == self.path.as_deref())
            .collect();
        let marks = squiggles(&self.text, &mine);
        let font = egui::FontId::monospace(12.0);
        let line_count = self.text.lines().count().max(1);
        // Lines are not wrapped (a wrapped line would put the gutter's numbers beside the wrong
        // lines, and the debugger's values after the wrong text): long lines scroll sideways.
        egui::ScrollArea::both()
            .id_salt("code_scroll")
            .show(ui, |ui| {
                ui.horizontal_top(|ui| {
                    let numbers: String = (1..=line_count).map(|n| format!("{n:>4}\n")).collect();
                    let gutter = ui.label(
                        egui::RichText::new(numbers)
                            .font(font.clone())
                            .color(egui::Color32::from_gray(110)),
                    );
                    let mut layouter = |ui: &egui::Ui, text: &dyn egui::TextBuffer, _wrap: f32| {
                        let mut job = highlight(text.as_str(), &marks, font.clone());
                        job.wrap.max_width = f32::INFINITY;
                        ui.fonts_mut(|f| f.layout_job(job))
                    };
                    let editor = egui::TextEdit::multiline(&mut self.text)
                        .id_salt("code_editor")
                        .code_editor()
                        .desired_width(f32::INFINITY)
                        .desired_rows(20)
                        .layouter(&mut layouter);
                    let output = editor.show(ui);
                    if let Some(a) = &self.annotations {
                        annotate(ui, &output, a, &font);
                    }
                    self.focused = output.response.has_focus();
                    let _ = egui::Response::clone(&output.response).labelled_by(gutter.id);
                    if let Some(line) = self.cursor_line.take() {
                        let index: usize = self
                            .text
                            .split_inclusive('\n')
                            .take(line.saturating_sub(1) as usize)
                            .map(|l| l.chars().count())
                            .sum();
                        let mut state = output.state.clone();
                        state
                            .cursor
                            .set_char_range(Some(egui::text::CCursorRange::one(
                                egui::text::CCursor::new(index),
                            )));
                        state.store(ui.ctx(), output.response.id);
                        output.response.request_focus();
                        self.cursor_line_shown = Some(line);
                    }
                    let response = output.response;
                    if !mine.is_empty() {
                        let messages: Vec<String> = mine
                            .iter()
                            .map(|d| format!("{}: {}", d.location(), d.message))
                            .collect();
                        let _ = egui::Response::clone(&response).on_hover_text(messages.join("\n"));
                    }
                });
            });
        actions
    }
}

/// The debugger's marks over the code: each line's values after it (a colour swatch before an
/// RGB value), the current step's line highlighted, lines that did not run greyed (the whole
/// trace greyed when it is from before the shader broke).
fn annotate(
    ui: &mut egui::Ui,
    output: &egui::text_edit::TextEditOutput,
    a: &super::debugger::Annotations,
    font: &egui::FontId,
) {
    let mut line = 1u32;
    let rows = &output.galley.rows;
    for (i, row) in rows.iter().enumerate() {
        let rect = row.rect().translate(output.galley_pos.to_vec2());
        let full = egui::Rect::from_min_max(
            egui::pos2(output.galley_pos.x, rect.top()),
            egui::pos2(output.response.rect.right(), rect.bottom()),
        );
        let painter = ui.painter_at(output.response.rect);
        if a.current == Some(line) {
            painter.rect_filled(
                full,
                0.0,
                egui::Color32::from_rgba_unmultiplied(255, 220, 80, 40),
            );
            if a.scroll {
                // Down to the line, not sideways: the line's start is kept in view.
                let start = egui::Rect::from_min_size(full.min, egui::vec2(1.0, full.height()));
                ui.scroll_to_rect(start, Some(egui::Align::Center));
            }
        } else if a.stale || !a.ran.contains(&line) {
            painter.rect_filled(full, 0.0, egui::Color32::from_black_alpha(110));
        }
        let last_of_line = row.ends_with_newline || i + 1 == rows.len();
        if last_of_line && let Some((text, swatch)) = a.values.get(&line) {
            let mut at = egui::pos2(rect.right() + 24.0, rect.top());
            if let Some(color) = swatch {
                let square =
                    egui::Rect::from_min_size(at + egui::vec2(0.0, 2.0), egui::vec2(10.0, 10.0));
                painter.rect_filled(square, 2.0, *color);
                at.x += 14.0;
            }
            let color = match a.stale {
                true => egui::Color32::from_gray(110),
                false => egui::Color32::from_rgb(150, 200, 255),
            };
            let label = egui::Label::new(egui::RichText::new(text).font(font.clone()).color(color));
            // As wide as the text, from the end of the line.
            let width = ui.fonts_mut(|f| {
                let galley = f.layout_no_wrap(text.clone(), font.clone(), color);
                galley.size().x
            });
            let room = egui::Rect::from_min_size(at, egui::vec2(width + 4.0, rect.height()));
            ui.put(room, label);
        }
        if row.ends_with_newline {
            line += 1;
        }
    }
}
