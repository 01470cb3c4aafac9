//! One recording site in the IR: the stores that record an event and its value's words, the
//! counts and quiet levels of repeating sites, and the entry point's "this is the traced pixel"
//! flag (see `ir` for the state they use).

use naga::{
    BinaryOperator, Binding, BuiltIn, Expression, Function, GlobalVariable, Handle, Span,
    Statement, Type, TypeInner, UniqueArena,
};

use super::ir::{Builder, Layout, Trace};
use super::shape::{Kind, Shape};

/// `on = all(vec2<u32>(position.xy) == pixel) && |position.z - depth[pixel]| <= 1e-6` (the depth
/// test only with a depth texture bound).
pub(super) fn pixel_flag(
    f: &mut Function,
    types: &mut UniqueArena<Type>,
    trace: &Trace,
    position: Place,
) -> naga::Block {
    let mut b = Builder::new(f);
    let pos = match position {
        Place::Argument(i, None) => b.constant(Expression::FunctionArgument(i)),
        Place::Argument(i, Some(member)) => {
            let arg = b.constant(Expression::FunctionArgument(i));
            b.expr(Expression::AccessIndex {
                base: arg,
                index: member,
            })
        }
    };
    let word = |b: &mut Builder, at: u32, buffer| {
        let index = b.u32(at);
        let base = b.constant(Expression::GlobalVariable(buffer));
        let pointer = b.expr(Expression::Access { base, index });
        b.expr(Expression::Load { pointer })
    };
    let buffer = trace.buffer;
    let x = word(&mut b, Layout::PIXEL_X, buffer);
    let y = word(&mut b, Layout::PIXEL_Y, buffer);
    let tolerance = b.constant(Expression::Literal(naga::Literal::F32(1e-6)));
    let u2 = types.insert(
        Type {
            name: None,
            inner: TypeInner::Vector {
                size: naga::VectorSize::Bi,
                scalar: naga::Scalar::U32,
            },
        },
        Span::UNDEFINED,
    );
    let xy = b.expr(Expression::Swizzle {
        size: naga::VectorSize::Bi,
        vector: pos,
        pattern: [
            naga::SwizzleComponent::X,
            naga::SwizzleComponent::Y,
            naga::SwizzleComponent::X,
            naga::SwizzleComponent::X,
        ],
    });
    let pixel = b.expr(Expression::As {
        expr: xy,
        kind: naga::ScalarKind::Uint,
        convert: Some(4),
    });
    let wanted = b.expr(Expression::Compose {
        ty: u2,
        components: vec![x, y],
    });
    let same = b.expr(Expression::Binary {
        op: naga::BinaryOperator::Equal,
        left: pixel,
        right: wanted,
    });
    let here = b.expr(Expression::Relational {
        fun: naga::RelationalFunction::All,
        argument: same,
    });
    // The scene pass: only the fragment at the depth the frame kept there (to a rounding: GL
    // reads depth back through another path than its depth test).
    let depth_ok = match trace.depth {
        None => b.constant(Expression::Literal(naga::Literal::Bool(true))),
        Some(depth) => {
            let image = b.constant(Expression::GlobalVariable(depth));
            let level = b.constant(Expression::Literal(naga::Literal::I32(0)));
            let texel = b.expr(Expression::ImageLoad {
                image,
                coordinate: pixel,
                array_index: None,
                sample: None,
                level: Some(level),
            });
            let kept = b.expr(Expression::AccessIndex {
                base: texel,
                index: 0,
            });
            let z = b.expr(Expression::AccessIndex {
                base: pos,
                index: 2,
            });
            let dz = b.expr(Expression::Binary {
                op: naga::BinaryOperator::Subtract,
                left: z,
                right: kept,
            });
            let dz = b.expr(Expression::Math {
                fun: naga::MathFunction::Abs,
                arg: dz,
                arg1: None,
                arg2: None,
                arg3: None,
            });
            b.expr(Expression::Binary {
                op: naga::BinaryOperator::LessEqual,
                left: dz,
                right: tolerance,
            })
        }
    };
    let on = b.expr(Expression::Binary {
        op: naga::BinaryOperator::LogicalAnd,
        left: here,
        right: depth_ok,
    });
    let flag = b.constant(Expression::GlobalVariable(trace.on));
    b.statement(Statement::Store {
        pointer: flag,
        value: on,
    });
    b.finish()
}

/// Loads private (or any) variable `v`.
fn load(b: &mut Builder, v: Handle<GlobalVariable>) -> Handle<Expression> {
    let pointer = b.constant(Expression::GlobalVariable(v));
    b.expr(Expression::Load { pointer })
}

fn store(b: &mut Builder, v: Handle<GlobalVariable>, value: Handle<Expression>) {
    let pointer = b.constant(Expression::GlobalVariable(v));
    b.statement(Statement::Store { pointer, value });
}

/// `buffer[index] = value`.
fn put(b: &mut Builder, trace: &Trace, index: Handle<Expression>, value: Handle<Expression>) {
    let base = b.constant(Expression::GlobalVariable(trace.buffer));
    let pointer = b.expr(Expression::Access { base, index });
    b.statement(Statement::Store { pointer, value });
}

fn add(b: &mut Builder, left: Handle<Expression>, right: Handle<Expression>) -> Handle<Expression> {
    b.expr(Expression::Binary {
        op: BinaryOperator::Add,
        left,
        right,
    })
}

/// Records event `event` and its value (`h`, of `shape`):
/// `if on && quiet == 0 { at = cursor; cursor += words + 1; data[at] = event + 1; data[at + 1 + k] = word k }`.
/// The value's words are taken apart inside the `if`, where only the traced invocation goes.
pub(super) fn site(
    b: &mut Builder,
    trace: &Trace,
    event: u32,
    value: Option<(Handle<Expression>, &Shape)>,
) {
    let words = value.map_or(0, |(_, s)| s.words());
    let on = load(b, trace.on);
    let quiet = load(b, trace.quiet);
    let zero = b.u32(0);
    let loud = b.expr(Expression::Binary {
        op: BinaryOperator::Equal,
        left: quiet,
        right: zero,
    });
    let want = b.expr(Expression::Binary {
        op: BinaryOperator::LogicalAnd,
        left: on,
        right: loud,
    });
    let mut r = b.nested();
    let at = load(&mut r, trace.cursor);
    let length = r.u32(words + 1);
    let next = add(&mut r, at, length);
    store(&mut r, trace.cursor, next);
    let data = r.u32(Layout::data(super::MAX_EVENTS));
    let first = add(&mut r, at, data);
    let id = r.u32(event + 1);
    put(&mut r, trace, first, id);
    let mut leaves = Vec::new();
    if let Some((h, shape)) = value {
        leaves_of(&mut r, h, shape, &mut leaves);
    }
    let (one, zero) = (r.u32(1), r.u32(0));
    for (k, (leaf, kind)) in leaves.into_iter().enumerate() {
        let word = match kind {
            Kind::U32 => leaf,
            Kind::F32 | Kind::I32 => r.expr(Expression::As {
                expr: leaf,
                kind: naga::ScalarKind::Uint,
                convert: None,
            }),
            Kind::Bool => r.expr(Expression::Select {
                condition: leaf,
                accept: one,
                reject: zero,
            }),
        };
        let offset = r.u32(k as u32 + 1);
        let index = add(&mut r, first, offset);
        put(&mut r, trace, index, word);
    }
    let accept = r.finish();
    b.statement(Statement::If {
        condition: want,
        accept,
        reject: naga::Block::new(),
    });
}

/// A repeating site's count (a loop's iterations, a function's calls): `count += 1`, written to
/// the buffer on the traced pixel; past the cap, quiet until `saved` (the quiet level where the
/// loop or call began) is restored.
pub(super) fn count(
    b: &mut Builder,
    trace: &Trace,
    (counter, event): (Handle<GlobalVariable>, u32),
    saved: Handle<Expression>,
) {
    let before = load(b, counter);
    let one = b.u32(1);
    let now = add(b, before, one);
    store(b, counter, now);
    let on = load(b, trace.on);
    let mut w = b.nested();
    let slot = w.u32(Layout::COUNTS + event);
    put(&mut w, trace, slot, now);
    let written = w.finish();
    b.statement(Statement::If {
        condition: on,
        accept: written,
        reject: naga::Block::new(),
    });
    let cap = b.u32(Layout::CAP);
    let past = b.expr(Expression::Binary {
        op: BinaryOperator::Greater,
        left: now,
        right: cap,
    });
    let mut q = b.nested();
    let level = q.expr(Expression::Load { pointer: saved });
    let one = q.u32(1);
    let raised = add(&mut q, level, one);
    store(&mut q, trace.quiet, raised);
    let quieted = q.finish();
    b.statement(Statement::If {
        condition: past,
        accept: quieted,
        reject: naga::Block::new(),
    });
}

/// `*local = quiet` (where a loop or a call begins).
pub(super) fn save_quiet(b: &mut Builder, trace: &Trace, local: Handle<Expression>) {
    let level = load(b, trace.quiet);
    b.statement(Statement::Store {
        pointer: local,
        value: level,
    });
}

/// `quiet = *local` (where it ends).
pub(super) fn restore_quiet(b: &mut Builder, trace: &Trace, local: Handle<Expression>) {
    let level = b.expr(Expression::Load { pointer: local });
    store(b, trace.quiet, level);
}

/// On the traced pixel, the cursor into the buffer's header (where the entry point returns).
pub(super) fn store_cursor(b: &mut Builder, trace: &Trace) {
    let on = load(b, trace.on);
    let mut w = b.nested();
    let cursor = load(&mut w, trace.cursor);
    let slot = w.u32(Layout::CURSOR);
    put(&mut w, trace, slot, cursor);
    let written = w.finish();
    b.statement(Statement::If {
        condition: on,
        accept: written,
        reject: naga::Block::new(),
    });
}

/// Where the fragment position is among an entry point's arguments: an argument, or a member of
/// a struct argument.
#[derive(Clone, Copy)]
pub(super) enum Place {
    Argument(u32, Option<u32>),
}

pub(super) fn position_of(f: &Function, types: &naga::UniqueArena<Type>) -> Option<Place> {
    let is_position =
        |b: &Option<Binding>| matches!(b, Some(Binding::BuiltIn(BuiltIn::Position { .. })));
    for (i, arg) in f.arguments.iter().enumerate() {
        if is_position(&arg.binding) {
            return Some(Place::Argument(i as u32, None));
        }
        if let TypeInner::Struct { members, .. } = &types[arg.ty].inner
            && let Some(m) = members.iter().position(|m| is_position(&m.binding))
        {
            return Some(Place::Argument(i as u32, Some(m as u32)));
        }
    }
    None
}

/// The scalar leaves of value `h` of `shape`, as expressions, in the order `Shape::decode` reads.
fn leaves_of(
    b: &mut Builder,
    h: Handle<Expression>,
    shape: &Shape,
    out: &mut Vec<(Handle<Expression>, Kind)>,
) {
    let at = |b: &mut Builder, index: u32| b.expr(Expression::AccessIndex { base: h, index });
    match shape {
        Shape::Scalar(k) => out.push((h, *k)),
        Shape::Vector(n, k) => {
            for i in 0..*n {
                let c = at(b, i);
                out.push((c, *k));
            }
        }
        Shape::Matrix { columns, rows } => {
            for c in 0..*columns {
                let column = at(b, c);
                for r in 0..*rows {
                    let x = b.expr(Expression::AccessIndex {
                        base: column,
                        index: r,
                    });
                    out.push((x, Kind::F32));
                }
            }
        }
        Shape::Struct(members) => {
            for (index, _, member) in members {
                let m = at(b, *index);
                leaves_of(b, m, member, out);
            }
        }
        Shape::Array { element, shown, .. } => {
            for i in 0..*shown {
                let e = at(b, i);
                leaves_of(b, e, element, out);
            }
        }
    }
}

/// The name of what a store writes: a `var` (or a private variable) and the path into it
/// (`out.color`, `v[2]`, `a[?]` for a dynamic index). None for what is not a variable.
pub(super) fn pointer_name(
    f: &Function,
    finfo: &naga::valid::FunctionInfo,
    types: &naga::UniqueArena<Type>,
    pointer: Handle<Expression>,
) -> Option<String> {
    match &f.expressions[pointer] {
        Expression::LocalVariable(v) => f.local_variables[*v].name.clone(),
        Expression::AccessIndex { base, index } => {
            let base_name = pointer_name(f, finfo, types, *base)?;
            let pointee = match finfo[*base].ty.inner_with(types) {
                TypeInner::Pointer { base, .. } => Some(&types[*base].inner),
                _ => None,
            };
            Some(match pointee {
                Some(TypeInner::Struct { members, .. }) => {
                    let member = members.get(*index as usize).and_then(|m| m.name.clone());
                    format!(
                        "{base_name}.{}",
                        member.unwrap_or_else(|| index.to_string())
                    )
                }
                _ => format!("{base_name}[{index}]"),
            })
        }
        Expression::Access { base, .. } => {
            Some(format!("{}[?]", pointer_name(f, finfo, types, *base)?))
        }
        _ => None,
    }
}
