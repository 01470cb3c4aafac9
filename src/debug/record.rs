//! One recording site in the IR: the calls that record an event and its value's words, and
//! the entry point's "this is the traced pixel" flag (see `ir` for the two functions they call).

use naga::{
    Binding, BuiltIn, Expression, Function, Handle, Span, Statement, Type, TypeInner, UniqueArena,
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

/// The calls that record event `event` and its value (`h`, of `shape`): `at = begin(event,
/// words)`, then one `put` per word.
pub(super) fn calls(
    b: &mut Builder,
    trace: &Trace,
    event: u32,
    value: Option<(Handle<Expression>, &Shape)>,
) {
    let words = value.map_or(0, |(_, s)| s.words());
    let event_lit = b.u32(event);
    let words_lit = b.u32(words);
    let one = b.u32(1);
    let zero = b.u32(0);
    let mut leaves = Vec::new();
    if let Some((h, shape)) = value {
        leaves_of(b, h, shape, &mut leaves);
    }
    let converted: Vec<Handle<Expression>> = leaves
        .into_iter()
        .map(|(leaf, kind)| match kind {
            Kind::U32 => leaf,
            Kind::F32 | Kind::I32 => b.expr(Expression::As {
                expr: leaf,
                kind: naga::ScalarKind::Uint,
                convert: None,
            }),
            Kind::Bool => b.expr(Expression::Select {
                condition: leaf,
                accept: one,
                reject: zero,
            }),
        })
        .collect();
    let ks: Vec<Handle<Expression>> = (0..converted.len() as u32).map(|k| b.u32(k)).collect();
    let at = b.constant(Expression::CallResult(trace.begin));
    b.statement(Statement::Call {
        function: trace.begin,
        arguments: vec![event_lit, words_lit],
        result: Some(at),
    });
    for (k, w) in ks.into_iter().zip(converted) {
        b.statement(Statement::Call {
            function: trace.put,
            arguments: vec![at, k, w],
            result: None,
        });
    }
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
