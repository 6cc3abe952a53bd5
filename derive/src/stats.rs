//! Operation counts of generated code, taken from the emitted Rust itself (parsed back with syn)
//! so that the figures describe what the compiler sees.

use std::collections::BTreeMap;

use serde::Serialize;
use syn::visit::Visit;

/// Operations in one function: each binary `*` and each binary `+`/`-` on f64 counts once, and
/// a multiply-add (`T::mul_add`) as one of each;
/// `trig` counts the calls that compute sines and cosines: one `sin_cos_joints` for all joint
/// angles, and each `kernel_sin`/`kernel_cos` (or libm `sin`/`cos`/`sin_cos`) of any other angle.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct OpCount {
    pub mul: usize,
    pub add: usize,
    /// How many of the products and sums are one fused multiply-add in the AVX2 variants.
    pub fma: usize,
    pub trig: usize,
}

#[derive(Default)]
struct Counter(OpCount);

impl<'ast> Visit<'ast> for Counter {
    fn visit_bin_op(&mut self, op: &'ast syn::BinOp) {
        match op {
            syn::BinOp::Mul(_) | syn::BinOp::MulAssign(_) => self.0.mul += 1,
            syn::BinOp::Add(_)
            | syn::BinOp::Sub(_)
            | syn::BinOp::AddAssign(_)
            | syn::BinOp::SubAssign(_) => self.0.add += 1,
            _ => {}
        }
    }

    fn visit_expr_method_call(&mut self, call: &'ast syn::ExprMethodCall) {
        if matches!(call.method.to_string().as_str(), "sin" | "cos" | "sin_cos") {
            self.0.trig += 1;
        }
        syn::visit::visit_expr_method_call(self, call);
    }

    fn visit_expr_call(&mut self, call: &'ast syn::ExprCall) {
        if let syn::Expr::Path(p) = &*call.func {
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
        syn::visit::visit_expr_call(self, call);
    }
}

/// Counts per function (methods of impl blocks and free functions) of a generated file.
pub fn count(code: &str) -> Result<BTreeMap<String, OpCount>, syn::Error> {
    let file: syn::File = syn::parse_str(code)?;
    let mut out = BTreeMap::new();
    struct Fns<'a>(&'a mut BTreeMap<String, OpCount>);
    impl<'ast> Visit<'ast> for Fns<'_> {
        fn visit_impl_item_fn(&mut self, f: &'ast syn::ImplItemFn) {
            let mut c = Counter::default();
            c.visit_block(&f.block);
            self.0.insert(f.sig.ident.to_string(), c.0);
        }
        fn visit_item_fn(&mut self, f: &'ast syn::ItemFn) {
            let mut c = Counter::default();
            c.visit_block(&f.block);
            self.0.insert(f.sig.ident.to_string(), c.0);
        }
    }
    Fns(&mut out).visit_file(&file);
    Ok(out)
}
