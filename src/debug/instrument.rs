//! Instrumenting one entry point of a pass's module: after every value the user's code computes,
//! a recording of it, guarded by "this invocation is the traced pixel".
//!
//! What is recorded, in execution order (`EventKind`): each function's entry and its arguments,
//! each `let` (a named expression, after the statement that evaluates it), each assignment (a
//! store to a `var`, with the path written: `out.color`), each branch taken (`if`, `else`, a
//! `switch` case), each loop iteration, and each return with its value; the entry point's return
//! is the pass's output. Only the recordings are added: every expression and statement of the
//! shader stays where it was, so textures, samplers, derivatives and shadow comparisons are the
//! GPU's own.

use naga::{
    Binding, BuiltIn, Expression, Function, FunctionArgument, Handle, Module, ResourceBinding,
    Span, Statement, Type, TypeInner,
};

use super::ir::{self, Builder, Trace};
use super::shape::{Shape, type_name};

/// What a recorded step is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum EventKind {
    /// A function starts (call depth + 1).
    Enter,
    Argument,
    Let,
    Assign,
    /// A branch ran: `if`, `else`, `case 3`, `default`.
    Branch(String),
    /// A loop's body starts again.
    Iteration,
    /// A function returns (call depth - 1), with its value if it has one.
    Return,
}

/// One place in the shader that records, and what it records.
#[derive(Debug, Clone)]
pub struct Event {
    pub kind: EventKind,
    /// The value's name (`let`/`var`/argument name, the function's for a return).
    pub name: String,
    /// The function it is in (undecorated).
    pub function: String,
    /// Which of the source map's files the function is from.
    pub file: usize,
    pub span: Span,
    /// The value's WGSL type and layout (none: the step has no value).
    pub value: Option<(String, Shape)>,
    /// Why a value is not recorded (its type, its size).
    pub unrecorded: Option<String>,
}

/// A module with one entry point instrumented.
pub struct Instrumented {
    pub module: Module,
    /// The instrumented module, validated.
    pub info: naga::valid::ModuleInfo,
    pub events: Vec<Event>,
    /// Where the trace buffer is bound.
    pub binding: ResourceBinding,
}

/// Why a pass cannot be traced.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InstrumentError {
    #[error("the shader has no fragment entry point `{0}`")]
    NoEntryPoint(String),
    #[error(
        "the pass binds {used} bind groups (0 to {last}) and the adapter allows {allowed}: the debugger needs one more for its trace buffer", last = used.saturating_sub(1)
    )]
    NoFreeGroup { used: u32, allowed: u32 },
    #[error("the instrumented shader did not validate ({0}); this is a toonbox bug")]
    Invalid(String),
}

/// Instruments entry point `entry` of `module` (validated: `info`); `file_of` says which file a
/// function (by name) is from. The trace buffer takes the first bind group neither the entry point
/// nor the pass's pipeline layout (its `layout` groups) uses, which must be below `max_groups`. With `depth`, a depth texture of the frame is bound
/// after the buffer, and only the fragment at the depth it holds at the pixel records (the scene
/// pass: the fragment the frame kept).
pub fn instrument(
    module: &Module,
    info: &naga::valid::ModuleInfo,
    entry: &str,
    (layout, max_groups): (u32, u32),
    depth: bool,
    file_of: &dyn Fn(Option<&str>) -> usize,
) -> Result<Instrumented, InstrumentError> {
    let index = (module.entry_points.iter())
        .position(|e| e.name == entry && e.stage == naga::ShaderStage::Fragment)
        .ok_or_else(|| InstrumentError::NoEntryPoint(entry.into()))?;
    let entry_info = info.get_entry_point(index);
    let used = (module.global_variables.iter())
        .filter(|(h, _)| !entry_info[*h].is_empty())
        .filter_map(|(_, g)| g.binding.as_ref().map(|b| b.group + 1))
        .max()
        .unwrap_or(0)
        .max(layout);
    if used >= max_groups {
        return Err(InstrumentError::NoFreeGroup {
            used,
            allowed: max_groups,
        });
    }
    // After every binding the module declares in that group (another entry point's, unused
    // here, may be there: the toon shader's probe is in group 3).
    let binding = ResourceBinding {
        group: used,
        binding: (module.global_variables.iter())
            .filter_map(|(_, g)| g.binding.as_ref())
            .filter(|b| b.group == used)
            .map(|b| b.binding + 1)
            .max()
            .unwrap_or(0),
    };
    let mut out = module.clone();
    // Events are numbered as the walk finds them; the buffer's layout needs their count, so the
    // recording functions are built first with room for the most events a shader may have, and
    // the count is checked after.
    let trace = ir::add(&mut out, binding, depth);
    let mut walk = Walk {
        types: out.types.clone(),
        globals: std::mem::take(&mut out.global_variables),
        constants: std::mem::take(&mut out.global_expressions),
        trace,
        events: Vec::new(),
        file_of,
        inits: Vec::new(),
        in_entry: false,
    };
    // The module's functions, as they were and as they are in the copy.
    let pairs: Vec<(Handle<Function>, Handle<Function>)> = (module.functions.iter())
        .map(|(h, _)| h)
        .zip(out.functions.iter().map(|(h, _)| h))
        .collect();
    // The traced entry point calls instrumented copies; the others (the vertex stage drawn with
    // it, another fragment entry point) keep calling the functions as they were. A function's
    // copy comes after its callees' copies, as the originals do.
    let mut copies: std::collections::HashMap<Handle<Function>, Handle<Function>> =
        Default::default();
    for (old, original) in pairs {
        let mut f = out.functions[original].clone();
        walk.function(&mut f, &info[old]);
        ir::remap_calls(&mut f, &|h| copies.get(&h).copied().unwrap_or(h));
        let copy = out.functions.append(f, Span::UNDEFINED);
        copies.insert(original, copy);
    }
    let Some(ep) = out.entry_points.iter_mut().find(|e| e.name == entry) else {
        return Err(InstrumentError::NoEntryPoint(entry.into()));
    };
    walk.entry(&mut ep.function, entry_info)?;
    ir::remap_calls(&mut ep.function, &|h| copies.get(&h).copied().unwrap_or(h));
    if walk.events.len() as u32 > MAX_EVENTS {
        return Err(InstrumentError::Invalid(format!(
            "{} recording sites, the most is {MAX_EVENTS}",
            walk.events.len()
        )));
    }
    out.types = walk.types;
    out.global_variables = walk.globals;
    out.global_expressions = walk.constants;
    let info = (crate::shader::compile::validator().validate(&out))
        .map_err(|e| InstrumentError::Invalid(e.as_inner().to_string()))?;
    Ok(Instrumented {
        module: out,
        info,
        events: walk.events,
        binding,
    })
}

/// The most recording sites one shader may have (each has a count word in the buffer).
pub const MAX_EVENTS: u32 = 1 << 16;

struct Walk<'a> {
    types: naga::UniqueArena<Type>,
    /// The module's global variables and constants, while the walk adds the sites' counters.
    globals: naga::Arena<naga::GlobalVariable>,
    constants: naga::Arena<Expression>,
    trace: Trace,
    events: Vec<Event>,
    file_of: &'a dyn Fn(Option<&str>) -> usize,
    /// The function's `var`s with an initial value not recorded yet, by where they are declared
    /// (last first): each is recorded before the first statement after its declaration.
    inits: Vec<(usize, Handle<naga::LocalVariable>)>,
    /// The walk is in the entry point.
    in_entry: bool,
}

impl Walk<'_> {
    fn function(&mut self, f: &mut Function, finfo: &naga::valid::FunctionInfo) {
        let body = std::mem::take(&mut f.body);
        let name = super::spans::plain_name(f.name.as_deref().unwrap_or("?"));
        let file = (self.file_of)(f.name.as_deref());
        let quiet = self.quiet_slot(f, "toonbox_quiet");
        let ctx = Context {
            function: name,
            file,
            result: f.result.as_ref().map(|r| r.ty),
            quiet,
            entry: self.in_entry,
        };
        self.inits = (f.local_variables.iter())
            .filter(|(_, v)| v.init.is_some())
            .map(|(h, _)| {
                let at = f
                    .local_variables
                    .get_span(h)
                    .to_range()
                    .map_or(0, |r| r.start);
                (at, h)
            })
            .collect();
        self.inits.sort_by(|a, b| b.cmp(a));
        let mut start = Builder::new(f);
        self.prologue(&mut start, finfo, &ctx);
        let mut head = start.finish();
        let body = self.block(f, finfo, &ctx, body);
        head.extend_block(body);
        let mut rest = Builder::new(f);
        self.place_inits(&mut rest, &ctx, usize::MAX);
        head.extend_block(rest.finish());
        if ctx.result.is_none() && !ends_in_return(&head) {
            let mut end = Builder::new(f);
            let (kind, name) = (EventKind::Return, ctx.function.clone());
            self.record(&mut end, &ctx, kind, name, None, Span::UNDEFINED);
            self.leaving(&mut end, &ctx);
            head.extend_block(end.finish());
        }
        f.body = head;
    }

    /// The entry point: the pixel flag first, then as any function.
    fn entry(
        &mut self,
        f: &mut Function,
        finfo: &naga::valid::FunctionInfo,
    ) -> Result<(), InstrumentError> {
        let position = super::record::position_of(f, &self.types);
        let position = match position {
            Some(p) => p,
            None => {
                let ty = self.types.insert(
                    Type {
                        name: None,
                        inner: TypeInner::Vector {
                            size: naga::VectorSize::Quad,
                            scalar: naga::Scalar::F32,
                        },
                    },
                    Span::UNDEFINED,
                );
                f.arguments.push(FunctionArgument {
                    name: Some("toonbox_position".into()),
                    ty,
                    binding: Some(Binding::BuiltIn(BuiltIn::Position { invariant: false })),
                });
                super::record::Place::Argument(f.arguments.len() as u32 - 1, None)
            }
        };
        let flag = super::record::pixel_flag(f, &mut self.types, &self.trace, position);
        self.in_entry = true;
        self.function(f, finfo);
        self.in_entry = false;
        let mut body = flag;
        body.extend_block(std::mem::take(&mut f.body));
        f.body = body;
        Ok(())
    }

    /// A function's entry, its arguments and its constant `let`s (those need no statement, so
    /// they are recorded where the function starts).
    fn prologue(&mut self, b: &mut Builder, finfo: &naga::valid::FunctionInfo, ctx: &Context) {
        let span = Span::UNDEFINED;
        super::record::save_quiet(b, &self.trace, ctx.quiet);
        let (kind, name) = (EventKind::Enter, ctx.function.clone());
        self.record_counted(b, ctx, (kind, name), span, ctx.quiet);
        let arguments: Vec<(u32, String, Handle<Type>)> = (b.f.arguments.iter().enumerate())
            .filter(|(_, a)| a.name.as_deref() != Some("toonbox_position"))
            .map(|(i, a)| {
                (
                    i as u32,
                    a.name.clone().unwrap_or_else(|| format!("arg{i}")),
                    a.ty,
                )
            })
            .collect();
        let argument_exprs: Vec<(Handle<Expression>, u32)> = (b.f.expressions.iter())
            .filter_map(|(h, e)| match e {
                Expression::FunctionArgument(i) => Some((h, *i)),
                _ => None,
            })
            .collect();
        for (i, name, ty) in arguments {
            let existing = argument_exprs
                .iter()
                .find(|(_, j)| *j == i)
                .map(|(h, _)| *h);
            let span = existing.map_or(Span::UNDEFINED, |h| b.f.expressions.get_span(h));
            let value = existing.unwrap_or_else(|| b.constant(Expression::FunctionArgument(i)));
            let inner = self.types[ty].inner.clone();
            self.record(
                b,
                ctx,
                EventKind::Argument,
                name,
                Some((value, inner)),
                span,
            );
        }
        let constants: Vec<(Handle<Expression>, String)> = (b.f.named_expressions.iter())
            .filter(|(h, _)| {
                matches!(
                    b.f.expressions[**h],
                    Expression::Literal(_) | Expression::Constant(_) | Expression::ZeroValue(_)
                )
            })
            .map(|(h, n)| (*h, n.clone()))
            .collect();
        for (h, name) in constants {
            let inner = finfo[h].ty.inner_with(&self.types).clone();
            let span = b.f.expressions.get_span(h);
            self.record(b, ctx, EventKind::Let, name, Some((h, inner)), span);
        }
    }

    fn block(
        &mut self,
        f: &mut Function,
        finfo: &naga::valid::FunctionInfo,
        ctx: &Context,
        block: naga::Block,
    ) -> naga::Block {
        let mut out = naga::Block::with_capacity(block.len());
        for (statement, span) in block.span_into_iter() {
            if let Some(range) = span.to_range().filter(|r| r.end > 0) {
                let mut b = Builder::new(f);
                self.place_inits(&mut b, ctx, range.start);
                out.extend_block(b.finish());
            }
            match statement {
                Statement::Emit(range) => {
                    out.push(Statement::Emit(range.clone()), span);
                    let named: Vec<(Handle<Expression>, String)> = range
                        .filter_map(|h| f.named_expressions.get(&h).map(|n| (h, n.clone())))
                        .collect();
                    let mut b = Builder::new(f);
                    for (h, name) in named {
                        let inner = finfo[h].ty.inner_with(&self.types).clone();
                        let span = b.f.expressions.get_span(h);
                        self.record(&mut b, ctx, EventKind::Let, name, Some((h, inner)), span);
                    }
                    out.extend_block(b.finish());
                }
                Statement::Store { pointer, value } => {
                    out.push(Statement::Store { pointer, value }, span);
                    if let Some(name) = super::record::pointer_name(f, finfo, &self.types, pointer)
                    {
                        let inner = finfo[value].ty.inner_with(&self.types).clone();
                        let mut b = Builder::new(f);
                        self.record(
                            &mut b,
                            ctx,
                            EventKind::Assign,
                            name,
                            Some((value, inner)),
                            span,
                        );
                        out.extend_block(b.finish());
                    }
                }
                Statement::If {
                    condition,
                    accept,
                    reject,
                } => {
                    let accept = self.branch(f, finfo, ctx, accept, "if", span);
                    let reject = self.branch(f, finfo, ctx, reject, "else", span);
                    out.push(
                        Statement::If {
                            condition,
                            accept,
                            reject,
                        },
                        span,
                    );
                }
                Statement::Switch { selector, cases } => {
                    let cases = cases
                        .into_iter()
                        .map(|case| {
                            let label = match case.value {
                                naga::SwitchValue::I32(v) => format!("case {v}"),
                                naga::SwitchValue::U32(v) => format!("case {v}u"),
                                naga::SwitchValue::Default => "default".to_string(),
                            };
                            naga::SwitchCase {
                                body: self.branch(f, finfo, ctx, case.body, &label, span),
                                ..case
                            }
                        })
                        .collect();
                    out.push(Statement::Switch { selector, cases }, span);
                }
                Statement::Loop {
                    body,
                    continuing,
                    break_if,
                } => {
                    // The quiet level where the loop starts, back when it ends: iterations
                    // past the cap record nothing.
                    let saved = self.quiet_slot(f, "toonbox_loop_quiet");
                    let mut b = Builder::new(f);
                    super::record::save_quiet(&mut b, &self.trace, saved);
                    out.extend_block(b.finish());
                    let mut b = Builder::new(f);
                    let iteration = (EventKind::Iteration, "loop".to_string());
                    self.record_counted(&mut b, ctx, iteration, span, saved);
                    let mut head = b.finish();
                    head.extend_block(self.block(f, finfo, ctx, body));
                    let continuing = self.block(f, finfo, ctx, continuing);
                    out.push(
                        Statement::Loop {
                            body: head,
                            continuing,
                            break_if,
                        },
                        span,
                    );
                    let mut b = Builder::new(f);
                    super::record::restore_quiet(&mut b, &self.trace, saved);
                    out.extend_block(b.finish());
                }
                Statement::Block(inner) => {
                    out.push(Statement::Block(self.block(f, finfo, ctx, inner)), span);
                }
                Statement::Return { value } => {
                    let mut b = Builder::new(f);
                    let recorded = value.map(|v| (v, finfo[v].ty.inner_with(&self.types).clone()));
                    self.record(
                        &mut b,
                        ctx,
                        EventKind::Return,
                        ctx.function.clone(),
                        recorded,
                        span,
                    );
                    self.leaving(&mut b, ctx);
                    out.extend_block(b.finish());
                    out.push(Statement::Return { value }, span);
                }
                Statement::Call {
                    function,
                    arguments,
                    result,
                } => {
                    out.push(
                        Statement::Call {
                            function,
                            arguments,
                            result,
                        },
                        span,
                    );
                    // `let x = f(…);` names the call's result.
                    if let Some(r) = result
                        && let Some(name) = f.named_expressions.get(&r).cloned()
                    {
                        let inner = finfo[r].ty.inner_with(&self.types).clone();
                        let mut b = Builder::new(f);
                        self.record(&mut b, ctx, EventKind::Let, name, Some((r, inner)), span);
                        out.extend_block(b.finish());
                    }
                }
                other => out.push(other, span),
            }
        }
        out
    }

    /// Records the initial value of each `var` declared before `before` (a span's start).
    fn place_inits(&mut self, b: &mut Builder, ctx: &Context, before: usize) {
        while let Some(&(at, v)) = self.inits.last() {
            if at >= before {
                break;
            }
            self.inits.pop();
            let var = &b.f.local_variables[v];
            let (Some(init), name, ty) = (var.init, var.name.clone(), var.ty) else {
                continue;
            };
            let span = b.f.local_variables.get_span(v);
            let inner = self.types[ty].inner.clone();
            let name = name.unwrap_or_else(|| "var".into());
            self.record(b, ctx, EventKind::Assign, name, Some((init, inner)), span);
        }
    }

    fn branch(
        &mut self,
        f: &mut Function,
        finfo: &naga::valid::FunctionInfo,
        ctx: &Context,
        block: naga::Block,
        label: &str,
        span: Span,
    ) -> naga::Block {
        let first = block.span_iter().next().map_or(span, |(_, s)| *s);
        let mut b = Builder::new(f);
        self.record(
            &mut b,
            ctx,
            EventKind::Branch(label.into()),
            label.into(),
            None,
            first,
        );
        let mut head = b.finish();
        head.extend_block(self.block(f, finfo, ctx, block));
        head
    }

    /// A local variable holding a quiet level, and the pointer to it.
    fn quiet_slot(&mut self, f: &mut Function, name: &str) -> Handle<Expression> {
        let local = f.local_variables.append(
            naga::LocalVariable {
                name: Some(name.into()),
                ty: self.trace.u32_ty,
                init: None,
            },
            Span::UNDEFINED,
        );
        f.expressions
            .append(Expression::LocalVariable(local), Span::UNDEFINED)
    }

    /// Where a function returns: the quiet level it was called at; the entry point writes its
    /// cursor.
    fn leaving(&mut self, b: &mut Builder, ctx: &Context) {
        super::record::restore_quiet(b, &self.trace, ctx.quiet);
        if ctx.entry {
            super::record::store_cursor(b, &self.trace);
        }
    }

    /// A repeating site (a function's entry, a loop's iteration): counted, and quiet past the cap
    /// until the level in `saved` is restored; then recorded as any site.
    fn record_counted(
        &mut self,
        b: &mut Builder,
        ctx: &Context,
        (kind, name): (EventKind, String),
        span: Span,
        saved: Handle<Expression>,
    ) {
        let event = self.events.len() as u32;
        let counter = ir::private(
            (&mut self.globals, &mut self.constants),
            &format!("toonbox_trace_count{event}"),
            self.trace.u32_ty,
            naga::Literal::U32(0),
        );
        super::record::count(b, &self.trace, (counter, event), saved);
        self.record(b, ctx, kind, name, None, span);
    }

    /// A new event, and the site that records it (`record::site`).
    fn record(
        &mut self,
        b: &mut Builder,
        ctx: &Context,
        kind: EventKind,
        name: String,
        value: Option<(Handle<Expression>, TypeInner)>,
        span: Span,
    ) {
        let (shape, unrecorded) = match &value {
            None => (None, None),
            Some((_, inner)) => match Shape::of(&self.types, inner) {
                Some(shape) => (Some(shape), None),
                None => (
                    None,
                    Some(format!(
                        "a {} is not recorded",
                        super::shape::wgsl_name(&self.types, inner)
                    )),
                ),
            },
        };
        let ty_name = value.as_ref().map(|(_, inner)| match inner {
            TypeInner::Struct { .. } => (self.types.iter())
                .find(|(_, t)| t.inner == *inner)
                .map_or_else(|| "struct".to_string(), |(_, t)| type_name(&self.types, t)),
            other => super::shape::wgsl_name(&self.types, other),
        });
        let event = self.events.len() as u32;
        self.events.push(Event {
            kind,
            name,
            function: ctx.function.clone(),
            file: ctx.file,
            span,
            value: shape.clone().zip(ty_name).map(|(s, t)| (t, s)),
            unrecorded,
        });
        let recorded = value.as_ref().map(|(h, _)| *h).zip(shape.as_ref());
        super::record::site(b, &self.trace, event, recorded);
    }
}

struct Context {
    function: String,
    file: usize,
    result: Option<Handle<Type>>,
    /// The local variable holding the quiet level the function was called at.
    quiet: Handle<Expression>,
    /// The function is the entry point.
    entry: bool,
}

fn ends_in_return(block: &naga::Block) -> bool {
    matches!(
        block.last(),
        Some(Statement::Return { .. } | Statement::Kill)
    )
}
