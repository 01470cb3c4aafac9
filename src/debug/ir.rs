//! The trace's own IR, added to a pass's module: the trace buffer, a per-invocation flag "this is
//! the traced pixel", and the two functions every recording calls.
//!
//! The buffer is one `array<atomic<u32>>` (`Layout` says where each part is): the pixel and depth
//! the host asks for, a cursor, an overflow count, one execution count per event, then the
//! records, each the event's number and its value's words. `tb_begin(event, words)` counts the
//! event and, only on the traced pixel and while the event is under its cap and the buffer has
//! room, claims the record's words and returns where its value goes (`NONE` otherwise);
//! `tb_put(at, k, word)` writes one word there. All control flow of a trace is inside these two:
//! a recording site is plain calls, so the shader's own code keeps the control flow it had
//! (derivatives and uniformity are unchanged).

use naga::{
    AddressSpace, BinaryOperator, Block, Expression, Function, FunctionArgument, FunctionResult,
    GlobalVariable, Handle, Literal, Module, ResourceBinding, Scalar, Span, Statement,
    StorageAccess, Type, TypeInner, UnaryOperator,
};

/// Where the parts of the trace buffer are, in words.
pub struct Layout;

impl Layout {
    pub const PIXEL_X: u32 = 0;
    pub const PIXEL_Y: u32 = 1;
    pub const CURSOR: u32 = 3;
    pub const OVERFLOW: u32 = 4;
    pub const COUNTS: u32 = 8;
    /// Records kept per event (its count goes on).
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

/// "No record": what `tb_begin` returns off the traced pixel.
pub const NONE: u32 = u32::MAX;

/// The handles the recording sites use.
pub struct Trace {
    pub buffer: Handle<GlobalVariable>,
    pub on: Handle<GlobalVariable>,
    /// The frame's depth, bound after the buffer (the scene pass: which fragment the frame kept).
    pub depth: Option<Handle<GlobalVariable>>,
    pub begin: Handle<naga::Function>,
    pub put: Handle<naga::Function>,
}

pub fn scalar_type(module: &mut Module, scalar: Scalar) -> Handle<Type> {
    module.types.insert(
        Type {
            name: None,
            inner: TypeInner::Scalar(scalar),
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

/// Adds the trace buffer (at `binding`), the frame's depth after it (with `depth`), the pixel flag
/// and the two recording functions.
pub fn add(module: &mut Module, binding: ResourceBinding, events: u32, depth: bool) -> Trace {
    let u32_ty = scalar_type(module, Scalar::U32);
    let bool_ty = scalar_type(module, Scalar::BOOL);
    let atomic = module.types.insert(
        Type {
            name: None,
            inner: TypeInner::Atomic(Scalar::U32),
        },
        Span::UNDEFINED,
    );
    let array = module.types.insert(
        Type {
            name: None,
            inner: TypeInner::Array {
                base: atomic,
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
    let on = module.global_variables.append(
        GlobalVariable {
            name: Some("toonbox_trace_on".into()),
            space: AddressSpace::Private,
            binding: None,
            ty: bool_ty,
            init: None,
            memory_decorations: naga::MemoryDecorations::empty(),
        },
        Span::UNDEFINED,
    );
    // naga wants a function before its callers: the two go first, the others after them.
    let old = std::mem::take(&mut module.functions);
    let begin =
        (module.functions).append(begin_function(buffer, on, u32_ty, events), Span::UNDEFINED);
    let put = module
        .functions
        .append(put_function(buffer, u32_ty), Span::UNDEFINED);
    let moved: Vec<Handle<Function>> = (old.into_inner().into_iter())
        .map(|f| module.functions.append(f, Span::UNDEFINED))
        .collect();
    let remap = |h: Handle<Function>| moved.get(h.index()).copied().unwrap_or(h);
    let functions = (module.functions.iter_mut().map(|(_, f)| f))
        .chain(module.entry_points.iter_mut().map(|e| &mut e.function));
    for f in
        functions.filter(|f| (f.name.as_deref()).is_none_or(|n| !n.starts_with("toonbox_trace")))
    {
        remap_calls(f, &remap);
    }
    Trace {
        buffer,
        on,
        depth,
        begin,
        put,
    }
}

fn argument(name: &str, ty: Handle<Type>) -> FunctionArgument {
    FunctionArgument {
        name: Some(name.into()),
        ty,
        binding: None,
    }
}

/// A pointer to word `index` of the buffer.
fn word(
    b: &mut Builder,
    buffer: Handle<GlobalVariable>,
    index: Handle<Expression>,
) -> Handle<Expression> {
    let base = b.constant(Expression::GlobalVariable(buffer));
    b.expr(Expression::Access { base, index })
}

/// `atomicAdd(pointer, value)`, returning the old value. (Plain loads and stores would do, as
/// only the traced invocation writes, but llvmpipe compiles them into more code.)
fn fetch_add(
    b: &mut Builder,
    u32_ty: Handle<Type>,
    pointer: Handle<Expression>,
    value: Handle<Expression>,
) -> Handle<Expression> {
    let old = b.constant(Expression::AtomicResult {
        ty: u32_ty,
        comparison: false,
    });
    b.statement(Statement::Atomic {
        pointer,
        fun: naga::AtomicFunction::Add,
        value,
        result: Some(old),
    });
    old
}

fn returning(value: Handle<Expression>) -> Block {
    Block::from_vec(vec![Statement::Return { value: Some(value) }])
}

/// `fn tb_begin(event: u32, words: u32) -> u32`: see the module's documentation.
fn begin_function(
    buffer: Handle<GlobalVariable>,
    on: Handle<GlobalVariable>,
    u32_ty: Handle<Type>,
    events: u32,
) -> Function {
    let mut f = Function {
        name: Some("toonbox_trace_begin".into()),
        arguments: vec![argument("event", u32_ty), argument("words", u32_ty)],
        result: Some(FunctionResult {
            ty: u32_ty,
            binding: None,
        }),
        ..Default::default()
    };
    let mut b = Builder::new(&mut f);
    let event = b.constant(Expression::FunctionArgument(0));
    let words = b.constant(Expression::FunctionArgument(1));
    let none = b.u32(NONE);
    let one = b.u32(1);
    // Every execution counts, on any pixel: only the traced one's count is read back.
    let flag = b.constant(Expression::GlobalVariable(on));
    let is_on = b.expr(Expression::Load { pointer: flag });
    let off = b.expr(Expression::Unary {
        op: UnaryOperator::LogicalNot,
        expr: is_on,
    });
    let reject = returning(none);
    b.statement(Statement::If {
        condition: off,
        accept: reject,
        reject: Block::new(),
    });
    let counts = b.u32(Layout::COUNTS);
    let slot = b.expr(Expression::Binary {
        op: BinaryOperator::Add,
        left: event,
        right: counts,
    });
    let count_ptr = word(&mut b, buffer, slot);
    let count = fetch_add(&mut b, u32_ty, count_ptr, one);
    let cap = b.u32(Layout::CAP);
    let capped = b.expr(Expression::Binary {
        op: BinaryOperator::GreaterEqual,
        left: count,
        right: cap,
    });
    let reject = returning(none);
    b.statement(Statement::If {
        condition: capped,
        accept: reject,
        reject: Block::new(),
    });
    let cursor_at = b.u32(Layout::CURSOR);
    let cursor_ptr = word(&mut b, buffer, cursor_at);
    let length = b.expr(Expression::Binary {
        op: BinaryOperator::Add,
        left: words,
        right: one,
    });
    let at = fetch_add(&mut b, u32_ty, cursor_ptr, length);
    let end = b.expr(Expression::Binary {
        op: BinaryOperator::Add,
        left: at,
        right: length,
    });
    let room = b.u32(Layout::DATA_WORDS);
    let full = b.expr(Expression::Binary {
        op: BinaryOperator::Greater,
        left: end,
        right: room,
    });
    // No room: count what was lost.
    let mut lost = b.nested();
    let overflow_at = lost.u32(Layout::OVERFLOW);
    let overflow_ptr = word(&mut lost, buffer, overflow_at);
    let one_more = lost.u32(1);
    fetch_add(&mut lost, u32_ty, overflow_ptr, one_more);
    let none_again = lost.u32(NONE);
    lost.statement(Statement::Return {
        value: Some(none_again),
    });
    let lost = lost.finish();
    b.statement(Statement::If {
        condition: full,
        accept: lost,
        reject: Block::new(),
    });
    let data = b.u32(Layout::data(events));
    let first = b.expr(Expression::Binary {
        op: BinaryOperator::Add,
        left: at,
        right: data,
    });
    let head = word(&mut b, buffer, first);
    b.statement(Statement::Store {
        pointer: head,
        value: event,
    });
    let value_at = b.expr(Expression::Binary {
        op: BinaryOperator::Add,
        left: first,
        right: one,
    });
    b.statement(Statement::Return {
        value: Some(value_at),
    });
    let body = b.finish();
    f.body = body;
    f
}

/// `fn tb_put(at: u32, k: u32, word: u32)`: the buffer's word `at + k` = `word`, unless `at` is
/// `NONE`.
fn put_function(buffer: Handle<GlobalVariable>, u32_ty: Handle<Type>) -> Function {
    let mut f = Function {
        name: Some("toonbox_trace_put".into()),
        arguments: vec![
            argument("at", u32_ty),
            argument("k", u32_ty),
            argument("word", u32_ty),
        ],
        ..Default::default()
    };
    let mut b = Builder::new(&mut f);
    let at = b.constant(Expression::FunctionArgument(0));
    let k = b.constant(Expression::FunctionArgument(1));
    let value = b.constant(Expression::FunctionArgument(2));
    let none = b.u32(NONE);
    let recording = b.expr(Expression::Binary {
        op: BinaryOperator::NotEqual,
        left: at,
        right: none,
    });
    let mut write = b.nested();
    let index = write.expr(Expression::Binary {
        op: BinaryOperator::Add,
        left: at,
        right: k,
    });
    let pointer = word(&mut write, buffer, index);
    write.statement(Statement::Store { pointer, value });
    let write = write.finish();
    b.statement(Statement::If {
        condition: recording,
        accept: write,
        reject: Block::new(),
    });
    let body = b.finish();
    f.body = body;
    f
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
