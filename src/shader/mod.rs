//! Shader sources and their validation.
//!
//! Built-in shaders are embedded in the binary (`scene::project::BUILTIN_FILES`); a project's own
//! `shaders/` on disk take precedence. Every source goes through naga (parse + validate) before wgpu
//! sees it, so a broken shader is reported with file, line and column instead of reaching the
//! driver. Live reload, imports and pass contracts build on this (see the issues that follow).

use thiserror::Error;

use crate::scene::Project;

#[derive(Debug, Error, Clone, PartialEq)]
pub enum ShaderError {
    #[error("{0}")]
    Read(String),
    #[error("{path}:{line}:{column}: {message}\n{rendered}")]
    Invalid {
        path: String,
        line: u32,
        column: u32,
        message: String,
        rendered: String,
    },
}

/// A WGSL source by pass name, e.g. `scene/toon` → `shaders/scene/toon.wgsl`.
pub fn source(project: &Project, name: &str) -> Result<String, ShaderError> {
    let path = format!("shaders/{name}.wgsl");
    let bytes = project
        .read(&path)
        .map_err(|e| ShaderError::Read(e.to_string()))?;
    String::from_utf8(bytes).map_err(|_| ShaderError::Read(format!("{path}: not UTF-8 text")))
}

/// Parses and validates WGSL with naga; on failure says where, with columns in characters.
pub fn validate(src: &str, path: &str) -> Result<naga::Module, ShaderError> {
    let invalid = |loc: Option<naga::SourceLocation>, message: String, rendered: String| {
        let (line, column) = loc.map_or((1, 1), |l| {
            let line_start = src[..l.offset as usize].rfind('\n').map_or(0, |i| i + 1);
            (
                l.line_number,
                src[line_start..l.offset as usize].chars().count() as u32 + 1,
            )
        });
        ShaderError::Invalid {
            path: path.into(),
            line,
            column,
            message,
            rendered,
        }
    };
    let module = naga::front::wgsl::parse_str(src).map_err(|e| {
        invalid(
            e.location(src),
            e.message().to_string(),
            e.emit_to_string_with_path(src, path),
        )
    })?;
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::default(),
    )
    .validate(&module)
    .map_err(|e| {
        invalid(
            e.location(src),
            e.as_inner().to_string(),
            e.emit_to_string_with_path(src, path),
        )
    })?;
    Ok(module)
}
