//! No branch of the built-in toon shader is decided by uniforms alone. lavapipe specialises (JITs
//! again) a shader on the uniform values that steer its control flow, per draw: a material's
//! uniform in an `if` cost seconds a frame, and once grew the editor by 300 MB a second through
//! the inspector's probes. Such decisions go through flat varyings or pipeline constants; `select`
//! is straight-line code and fine. This walks naga's IR of `shaders/scene/toon.wgsl`: an
//! expression is constant (literals, constants, pipeline overrides), uniform (built only from
//! those and loads of uniform buffers, function arguments included where every call passes one),
//! or varying; an `if` or `switch` on a uniform expression fails the test, naming its function.

use naga::{AddressSpace, Expression, Handle, Statement};
use toonbox::shader::passes::PassId;
use toonbox::shader::{Library, compile};

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Kind {
    Constant,
    Uniform,
    Varying,
}

/// The kind of each expression of `function`, its arguments' kinds given.
fn kinds(module: &naga::Module, function: &naga::Function, args: &[Kind]) -> Vec<Kind> {
    let mut out: Vec<Kind> = Vec::with_capacity(function.expressions.len());
    for (_, e) in function.expressions.iter() {
        // Naga's arenas put an expression after the ones it reads.
        let of = |h: Handle<Expression>| out[h.index()];
        let all =
            |hs: &[Handle<Expression>]| hs.iter().map(|&h| of(h)).max().unwrap_or(Kind::Constant);
        let kind = match e {
            Expression::Literal(_)
            | Expression::Constant(_)
            | Expression::Override(_)
            | Expression::ZeroValue(_) => Kind::Constant,
            Expression::GlobalVariable(g) => match module.global_variables[*g].space {
                AddressSpace::Uniform => Kind::Uniform,
                _ => Kind::Varying,
            },
            Expression::FunctionArgument(i) => {
                args.get(*i as usize).copied().unwrap_or(Kind::Varying)
            }
            Expression::Load { pointer } => of(*pointer),
            Expression::Access { base, index } => of(*base).max(of(*index)),
            Expression::AccessIndex { base, .. } => of(*base),
            Expression::Compose { components, .. } => all(components),
            Expression::Splat { value, .. } => of(*value),
            Expression::Swizzle { vector, .. } => of(*vector),
            Expression::Unary { expr, .. } => of(*expr),
            Expression::Binary { left, right, .. } => of(*left).max(of(*right)),
            Expression::Select {
                condition,
                accept,
                reject,
            } => all(&[*condition, *accept, *reject]),
            Expression::Relational { argument, .. } => of(*argument),
            Expression::Math {
                arg,
                arg1,
                arg2,
                arg3,
                ..
            } => {
                let rest: Vec<_> = [arg1, arg2, arg3].into_iter().flatten().copied().collect();
                of(*arg).max(all(&rest))
            }
            Expression::As { expr, .. } => of(*expr),
            // Locals, call results, samples, builtins: what the pass draws decides them.
            _ => Kind::Varying,
        };
        out.push(kind);
    }
    out
}

/// Every statement of `block`, nested ones too.
fn walk<'a>(block: &'a naga::Block, out: &mut Vec<&'a Statement>) {
    for s in block.iter() {
        out.push(s);
        match s {
            Statement::Block(b) => walk(b, out),
            Statement::If { accept, reject, .. } => {
                walk(accept, out);
                walk(reject, out);
            }
            Statement::Switch { cases, .. } => cases.iter().for_each(|c| walk(&c.body, out)),
            Statement::Loop {
                body, continuing, ..
            } => {
                walk(body, out);
                walk(continuing, out);
            }
            _ => {}
        }
    }
}

/// The functions in which a branch is decided by uniforms alone, following every call with the
/// kinds of its own arguments (a function called once with a uniform and once with a varying is
/// judged at each call, as each entry point's inlined copy is compiled).
fn uniform_branches(module: &naga::Module) -> Vec<String> {
    fn visit(
        module: &naga::Module,
        function: &naga::Function,
        args: Vec<Kind>,
        seen: &mut std::collections::BTreeSet<(String, Vec<Kind>)>,
        wrong: &mut Vec<String>,
    ) {
        let name = function.name.clone().unwrap_or_default();
        if !seen.insert((name.clone(), args.clone())) {
            return;
        }
        let kind = kinds(module, function, &args);
        let mut statements = Vec::new();
        walk(&function.body, &mut statements);
        for s in statements {
            match s {
                Statement::If { condition: e, .. } | Statement::Switch { selector: e, .. }
                    if kind[e.index()] == Kind::Uniform =>
                {
                    wrong.push(name.clone());
                }
                Statement::Call {
                    function: callee,
                    arguments,
                    ..
                } => {
                    let passed = arguments.iter().map(|a| kind[a.index()]).collect();
                    visit(module, &module.functions[*callee], passed, seen, wrong);
                }
                _ => {}
            }
        }
    }
    let mut seen = std::collections::BTreeSet::new();
    let mut wrong = Vec::new();
    for ep in &module.entry_points {
        let args = vec![Kind::Varying; ep.function.arguments.len()];
        visit(module, &ep.function, args, &mut seen, &mut wrong);
    }
    wrong.sort();
    wrong.dedup();
    wrong
}

#[test]
fn no_branch_of_the_toon_shader_is_decided_by_uniforms_alone() {
    let path = PassId::Scene.shader();
    let compiled = compile(&Library::default(), path, None).expect("the built-in toon shader");
    let wrong = uniform_branches(&compiled.module);
    assert!(
        wrong.is_empty(),
        "{path}: a branch decided by uniforms alone in {wrong:?} (use a flat varying, a pipeline \
         constant or select)"
    );
}

#[test]
fn the_check_sees_a_uniform_branch_through_a_call_and_passes_a_varying_one() {
    let source = r#"
struct M { x: vec4<f32> };
@group(0) @binding(0) var<uniform> m: M;
override ON: bool = true;
fn pick(split: bool, v: f32) -> f32 {
    var out = v;
    if split { out = 2.0 * v; }
    return out;
}
@fragment
fn fs_a(@location(0) @interpolate(flat) f: f32) -> @location(0) vec4<f32> {
    var c = pick(f > 0.5, f);
    if ON && f > 0.0 { c += 1.0; }
    return vec4<f32>(select(c, 0.0, m.x.y > 0.5));
}
@fragment
fn fs_b(@location(0) @interpolate(flat) f: f32) -> @location(0) vec4<f32> {
    return vec4<f32>(pick(m.x.x > 0.5, f));
}
"#;
    let module = naga::front::wgsl::parse_str(source).expect("the test's WGSL");
    assert_eq!(uniform_branches(&module), ["pick"]);
}
