//! Operation counts of generated code, taken from the emitted Rust itself (parsed back with syn)
//! so that the figures describe what the compiler sees.

use std::collections::BTreeMap;

use serde::Serialize;

/// Operations in one function: each binary `*` and each binary `+`/`-` on f64 counts once, and
/// a multiply-add (`T::mul_add`) as one of each;
/// `trig` counts the calls that compute sines and cosines: one `sin_cos_joints` for all joint
/// angles, and each `kernel_sin`/`kernel_cos` (or libm `sin`/`cos`/`sin_cos`) of any other angle.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct OpCount {
    /// Products.
    pub mul: usize,
    /// Sums and differences.
    pub add: usize,
    /// How many of the products and sums are one fused multiply-add in the AVX2 variants.
    pub fma: usize,
    /// Sine and cosine calls.
    pub trig: usize,
}

#[derive(Default)]
struct Counter(OpCount);

/// A walk over the expressions generated code is made of. (syn's `visit` feature would do it,
/// but a second build of syn with it costs the test build more than these lines.)
impl Counter {
    fn block(&mut self, b: &syn::Block) {
        for s in &b.stmts {
            match s {
                syn::Stmt::Local(l) => {
                    if let Some(init) = &l.init {
                        self.expr(&init.expr);
                        if let Some((_, e)) = &init.diverge {
                            self.expr(e);
                        }
                    }
                }
                syn::Stmt::Expr(e, _) => self.expr(e),
                // A function inside a function (the CPU-dispatch template's bodies) counts
                // toward the one that holds it.
                syn::Stmt::Item(item) => functions(item, &mut |_, b| self.block(b)),
                syn::Stmt::Macro(_) => {}
            }
        }
    }

    fn bin_op(&mut self, op: &syn::BinOp) {
        match op {
            syn::BinOp::Mul(_) | syn::BinOp::MulAssign(_) => self.0.mul += 1,
            syn::BinOp::Add(_)
            | syn::BinOp::Sub(_)
            | syn::BinOp::AddAssign(_)
            | syn::BinOp::SubAssign(_) => self.0.add += 1,
            _ => {}
        }
    }

    fn call(&mut self, func: &syn::Expr) {
        if let syn::Expr::Path(p) = func {
            let last = p.path.segments.last().map(|s| s.ident.to_string());
            match last.as_deref() {
                Some("sin_cos_joints" | "sin_cos_lanes" | "kernel_sin" | "kernel_cos") => {
                    self.0.trig += 1
                }
                // a·b + c, fused in the AVX2 variants: still one product and one sum.
                Some("mul_add") => {
                    self.0.mul += 1;
                    self.0.add += 1;
                    self.0.fma += 1;
                }
                _ => {}
            }
        }
    }

    fn exprs<'a>(&mut self, es: impl IntoIterator<Item = &'a syn::Expr>) {
        es.into_iter().for_each(|e| self.expr(e));
    }

    fn expr(&mut self, e: &syn::Expr) {
        use syn::Expr as E;
        match e {
            E::Binary(b) => {
                self.bin_op(&b.op);
                self.exprs([&*b.left, &*b.right]);
            }
            E::Call(c) => {
                self.call(&c.func);
                self.expr(&c.func);
                self.exprs(&c.args);
            }
            E::MethodCall(m) => {
                if matches!(m.method.to_string().as_str(), "sin" | "cos" | "sin_cos") {
                    self.0.trig += 1;
                }
                self.expr(&m.receiver);
                self.exprs(&m.args);
            }
            E::Array(a) => self.exprs(&a.elems),
            E::Tuple(t) => self.exprs(&t.elems),
            E::Assign(a) => self.exprs([&*a.left, &*a.right]),
            E::Index(i) => self.exprs([&*i.expr, &*i.index]),
            E::Repeat(r) => self.exprs([&*r.expr, &*r.len]),
            E::Unary(u) => self.expr(&u.expr),
            E::Paren(p) => self.expr(&p.expr),
            E::Group(g) => self.expr(&g.expr),
            E::Field(f) => self.expr(&f.base),
            E::Cast(c) => self.expr(&c.expr),
            E::Reference(r) => self.expr(&r.expr),
            E::Closure(c) => self.expr(&c.body),
            E::Block(b) => self.block(&b.block),
            E::Unsafe(u) => self.block(&u.block),
            E::Loop(l) => self.block(&l.body),
            E::ForLoop(f) => {
                self.expr(&f.expr);
                self.block(&f.body);
            }
            E::If(i) => {
                self.expr(&i.cond);
                self.block(&i.then_branch);
                if let Some((_, e)) = &i.else_branch {
                    self.expr(e);
                }
            }
            E::Match(m) => {
                self.expr(&m.expr);
                for arm in &m.arms {
                    self.expr(&arm.body);
                }
            }
            E::Return(r) => self.exprs(r.expr.as_deref()),
            E::Let(l) => self.expr(&l.expr),
            E::Struct(s) => {
                self.exprs(s.fields.iter().map(|f| &f.expr));
                self.exprs(s.rest.as_deref());
            }
            E::Try(t) => self.expr(&t.expr),
            _ => {}
        }
    }
}

/// Counts per function (methods of impl blocks and free functions) of a generated file.
pub fn count(code: &str) -> Result<BTreeMap<String, OpCount>, syn::Error> {
    let file: syn::File = syn::parse_str(code)?;
    let mut out = BTreeMap::new();
    let mut add = |name: &syn::Ident, body: &syn::Block| {
        let mut c = Counter::default();
        c.block(body);
        out.insert(name.to_string(), c.0);
    };
    for item in &file.items {
        functions(item, &mut add);
    }
    Ok(out)
}

/// The functions of an item: itself, the methods of an impl, those inside a module. The robot's
/// data (the `Robot` impl, and methods returning `&'static` names) compute nothing and are left
/// out.
fn functions(item: &syn::Item, add: &mut impl FnMut(&syn::Ident, &syn::Block)) {
    match item {
        syn::Item::Fn(f) => add(&f.sig.ident, &f.block),
        syn::Item::Impl(i) if !is_robot_impl(i) => {
            for it in &i.items {
                match it {
                    syn::ImplItem::Fn(f) if !returns_reference(&f.sig) => {
                        add(&f.sig.ident, &f.block)
                    }
                    _ => {}
                }
            }
        }
        syn::Item::Mod(m) => {
            for it in m.content.iter().flat_map(|(_, items)| items) {
                functions(it, add);
            }
        }
        _ => {}
    }
}

/// Whether `i` implements the runtime's `Robot` trait (the robot's data).
fn is_robot_impl(i: &syn::ItemImpl) -> bool {
    let last = i.trait_.as_ref().and_then(|(path, _)| path.segments.last());
    last.is_some_and(|s| s.ident == "Robot")
}

/// Whether a function returns a reference (names and tables, not a computation).
fn returns_reference(sig: &syn::Signature) -> bool {
    matches!(&sig.output, syn::ReturnType::Type(_, t) if matches!(**t, syn::Type::Reference(_)))
}
