//! The trace's own IR, added to a pass's module: the trace buffer, and the per-invocation state a
//! recording reads: "this is the traced pixel", the cursor, and "quiet" (recording suppressed).
//!
//! The buffer is one `array<u32>` (`Layout` says where each part is): the pixel the host asks
//! for, the final cursor, an execution count per repeating site (a loop's iteration, a function's
//! entry), then the records, each `event + 1` and its value's words (a 0 ends them). The cursor,
//! the counts and the quiet level live in private variables, which the driver keeps in
//! registers: a recording site is one `if` around its stores (see `record.rs`), so the shader's
//! own code keeps the control flow it had (derivatives and uniformity are unchanged), and the
//! instrumented shader stays as small as it can be (on llvmpipe every store to a buffer becomes a
//! loop over the SIMD lanes, and those dominate its compile time).

use naga::{
    AddressSpace, Block, Expression, Function, GlobalVariable, Handle, Literal, Module,
    ResourceBinding, Scalar, Span, Statement, StorageAccess, Type, TypeInner,
};

/// Where the parts of the trace buffer are, in words.
pub struct Layout;

impl Layout {
    pub const PIXEL_X: u32 = 0;
    pub const PIXEL_Y: u32 = 1;
    /// The cursor when the entry point returned (words the records wanted).
    pub const CURSOR: u32 = 2;
    pub const COUNTS: u32 = 8;
    /// Records kept per repeating site: a loop's first iterations, a function's first calls.
    pub const CAP: u32 = 256;
    /// Room for records, in words.
    pub const DATA_WORDS: u32 = 1 << 20;

    /// Where the records start for `events` events.
    pub fn data(events: u32) -> u32 {
        Self::COUNTS + events
    }

    /// The buffer's size in bytes for `events` events.
    pub fn bytes(events: u32) -> u64 {
        (Self::data(events) as u64 + Self::DATA_WORDS as u64) * 4
    }
}

/// The globals the recording sites use.
pub struct Trace {
    pub buffer: Handle<GlobalVariable>,
    /// The frame's depth, bound after the buffer (the scene pass: which fragment the frame kept).
    pub depth: Option<Handle<GlobalVariable>>,
    /// Private: this invocation is the traced pixel.
    pub on: Handle<GlobalVariable>,
    /// Private: the next record's offset in the data.
    pub cursor: Handle<GlobalVariable>,
    /// Private: above 0, nothing records (a loop or a function past its cap).
    pub quiet: Handle<GlobalVariable>,
    pub u32_ty: Handle<Type>,
}

pub fn scalar_type(types: &mut naga::UniqueArena<Type>, scalar: Scalar) -> Handle<Type> {
    types.insert(
        Type {
            name: None,
            inner: TypeInner::Scalar(scalar),
        },
        Span::UNDEFINED,
    )
}

/// A private variable of type `ty`, initialised to `init` (a constant of the module: `globals`
/// and `constants` are the module's global variables and global expressions).
pub fn private(
    (globals, constants): (
        &mut naga::Arena<GlobalVariable>,
        &mut naga::Arena<Expression>,
    ),
    name: &str,
    ty: Handle<Type>,
    init: Literal,
) -> Handle<GlobalVariable> {
    let init = constants.append(Expression::Literal(init), Span::UNDEFINED);
    globals.append(
        GlobalVariable {
            name: Some(name.into()),
            space: AddressSpace::Private,
            binding: None,
            ty,
            init: Some(init),
            memory_decorations: naga::MemoryDecorations::empty(),
        },
        Span::UNDEFINED,
    )
}

/// Builds statements of one function, emitting each expression that needs it before the next
/// statement.
pub struct Builder<'f> {
    pub f: &'f mut Function,
    out: Block,
    /// The first and last expression waiting for an emit.
    pending: Option<(Handle<Expression>, Handle<Expression>)>,
}

impl<'f> Builder<'f> {
    pub fn new(f: &'f mut Function) -> Self {
        Self {
            f,
            out: Block::new(),
            pending: None,
        }
    }

    /// A builder for a block inside this one (what this one has pending is emitted first).
    pub fn nested(&mut self) -> Builder<'_> {
        self.flush();
        Builder::new(self.f)
    }

    /// An expression that needs no emit (a literal, an argument, a global, a statement's result).
    pub fn constant(&mut self, e: Expression) -> Handle<Expression> {
        self.flush();
        self.f.expressions.append(e, Span::UNDEFINED)
    }

    pub fn u32(&mut self, x: u32) -> Handle<Expression> {
        self.constant(Expression::Literal(Literal::U32(x)))
    }

    /// An expression evaluated here (emitted before the next statement).
    pub fn expr(&mut self, e: Expression) -> Handle<Expression> {
        let h = self.f.expressions.append(e, Span::UNDEFINED);
        let first = self.pending.map_or(h, |(first, _)| first);
        self.pending = Some((first, h));
        h
    }

    fn flush(&mut self) {
        if let Some((first, last)) = self.pending.take() {
            let range = naga::Range::new_from_bounds(first, last);
            self.out.push(Statement::Emit(range), Span::UNDEFINED);
        }
    }

    pub fn statement(&mut self, s: Statement) {
        self.flush();
        self.out.push(s, Span::UNDEFINED);
    }

    pub fn finish(mut self) -> Block {
        self.flush();
        self.out
    }
}

/// Adds the trace buffer (at `binding`), the frame's depth after it (with `depth`) and the
/// private state.
pub fn add(module: &mut Module, binding: ResourceBinding, depth: bool) -> Trace {
    let u32_ty = scalar_type(&mut module.types, Scalar::U32);
    let bool_ty = scalar_type(&mut module.types, Scalar::BOOL);
    let array = module.types.insert(
        Type {
            name: None,
            inner: TypeInner::Array {
                base: u32_ty,
                size: naga::ArraySize::Dynamic,
                stride: 4,
            },
        },
        Span::UNDEFINED,
    );
    let buffer = module.global_variables.append(
        GlobalVariable {
            name: Some("toonbox_trace".into()),
            space: AddressSpace::Storage {
                access: StorageAccess::LOAD | StorageAccess::STORE,
            },
            binding: Some(binding),
            ty: array,
            init: None,
            memory_decorations: naga::MemoryDecorations::empty(),
        },
        Span::UNDEFINED,
    );
    let depth = depth.then(|| {
        let ty = module.types.insert(
            Type {
                name: None,
                inner: TypeInner::Image {
                    dim: naga::ImageDimension::D2,
                    arrayed: false,
                    class: naga::ImageClass::Sampled {
                        kind: naga::ScalarKind::Float,
                        multi: false,
                    },
                },
            },
            Span::UNDEFINED,
        );
        module.global_variables.append(
            GlobalVariable {
                name: Some("toonbox_trace_depth".into()),
                space: AddressSpace::Handle,
                binding: Some(ResourceBinding {
                    group: binding.group,
                    binding: binding.binding + 1,
                }),
                ty,
                init: None,
                memory_decorations: naga::MemoryDecorations::empty(),
            },
            Span::UNDEFINED,
        )
    });
    let (globals, constants) = (&mut module.global_variables, &mut module.global_expressions);
    let on = private(
        (globals, constants),
        "toonbox_trace_on",
        bool_ty,
        Literal::Bool(false),
    );
    let cursor = private(
        (globals, constants),
        "toonbox_trace_cursor",
        u32_ty,
        Literal::U32(0),
    );
    let quiet = private(
        (globals, constants),
        "toonbox_trace_quiet",
        u32_ty,
        Literal::U32(0),
    );
    Trace {
        buffer,
        depth,
        on,
        cursor,
        quiet,
        u32_ty,
    }
}

/// Points every call of `f` (its statements and their result expressions) at `remap(callee)`.
pub fn remap_calls(f: &mut Function, remap: &dyn Fn(Handle<Function>) -> Handle<Function>) {
    for (_, e) in f.expressions.iter_mut() {
        if let Expression::CallResult(callee) = e {
            *callee = remap(*callee);
        }
    }
    each_statement(&mut f.body, &mut |s| {
        if let Statement::Call { function, .. } = s {
            *function = remap(*function);
        }
    });
}

/// Runs `visit` on every statement of `block` and of the blocks inside it.
fn each_statement(block: &mut Block, visit: &mut impl FnMut(&mut Statement)) {
    for (statement, _) in block.span_iter_mut() {
        visit(statement);
        match statement {
            Statement::Block(inner) => each_statement(inner, visit),
            Statement::If { accept, reject, .. } => {
                each_statement(accept, visit);
                each_statement(reject, visit);
            }
            Statement::Switch { cases, .. } => {
                for case in cases {
                    each_statement(&mut case.body, visit);
                }
            }
            Statement::Loop {
                body, continuing, ..
            } => {
                each_statement(body, visit);
                each_statement(continuing, visit);
            }
            _ => {}
        }
    }
}
