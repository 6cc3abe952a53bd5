//! How a function's body is compiled: once for the compile target, or in CPU variants (AVX2 +
//! FMA, AVX-512) chosen at run time.

use super::*;

/// How a function's body is compiled. The body is generic over the tangent type `T` of the
/// derivatives it takes in all directions at once, which is also its `Arith` (whether each
/// a·b + c is one fused operation, see `fusable_products`).
///
/// With no variant it is compiled once, for the compile target: `NativeTangent` is `Avx4` where
/// the target enables AVX2 and FMA (`-C target-cpu=native` on such a CPU), else the portable
/// type (SSE2 on x86_64). With `avx2` it is compiled twice, AVX2 + FMA taken at run time where
/// the CPU has them, and the portable type else; `avx512` adds a third compilation of τ (see
/// [`Dispatch::wide_function`]) and of M, C, Y, `all_terms` and the derivatives (see
/// [`Dispatch::wide_avx2_function`]). The variants agree to rounding; the same variant always
/// gives the same bits.
pub(super) struct Dispatch<'a> {
    pub(super) rt: &'a TokenStream,
    pub(super) dof: usize,
    /// Entries of q: `dof` for an arm, NQ for a floating robot (whose other vectors have NV).
    pub(super) nq: usize,
    pub(super) params: usize,
    pub(super) avx2: bool,
    pub(super) avx512: bool,
}

impl Dispatch<'_> {
    /// `fn name(args) -> ret`: each argument `&[f64; N]`, `theta` `&[f64; P]`.
    pub(super) fn function(
        &self,
        name: &str,
        args: &[&str],
        ret: TokenStream,
        body: TokenStream,
    ) -> TokenStream {
        self.variants(name, args, ret, body, None, None)
    }

    /// [`Self::function`] with a third variant where the CPU has AVX-512 (variant `avx512`):
    /// the same AVX2 code, which the compiler then gives 32 vector registers instead of 16, so
    /// that it spills less (the UR5's τ: 197 stack accesses instead of 370, 69.0 → 67.1 ns on
    /// a Xeon). On matrices the compiler's SLP vectoriser joins stores into 512-bit registers,
    /// and on that Xeon the core's 512-bit mode then cost more than the spills saved (Panda Y
    /// 187 → 231 ns, the UR5's C 104 → 153): those take [`Self::wide_avx2_function`].
    pub(super) fn wide_function(
        &self,
        name: &str,
        args: &[&str],
        ret: TokenStream,
        body: TokenStream,
    ) -> TokenStream {
        self.variants(
            name,
            args,
            ret,
            body,
            self.avx512.then_some(Wide::Arith),
            None,
        )
    }

    /// [`Self::function`] with a third variant on an AMD CPU with AVX-512 (`has_avx512_amd`),
    /// for the bodies that spill most, the matrices and the tangents: the AVX2 code on
    /// `Avx4Wide`, with 32 vector registers instead of 16 and the sin/cos kernel out of line on
    /// 256 bits. Against the AVX2 variant on a Zen 5, the same bits, `benches/ab` (medians of
    /// four copies), UR5 and Panda: M 0.95 and 0.90 of the time, C 0.86 and 0.95, Y 0.95 and
    /// 0.87, `all_terms` 0.90 and 0.72, ∂τ 0.85 and 0.85, ∂q̈ 0.85 and 0.87. g and the forward
    /// dynamics gained under 3 % and keep two variants. Intel cores, on which 512-bit stores
    /// slowed Y and C (see [`Self::wide_function`]), keep the AVX2 variant.
    pub(super) fn wide_avx2_function(
        &self,
        name: &str,
        args: &[&str],
        ret: TokenStream,
        body: TokenStream,
    ) -> TokenStream {
        self.wide_avx2_function_with(name, args, ret, body, None)
    }

    /// [`Self::wide_avx2_function`] with another body for the AVX-512 variant, where a form
    /// that spills on 16 registers is the faster one on 32.
    pub(super) fn wide_avx2_function_with(
        &self,
        name: &str,
        args: &[&str],
        ret: TokenStream,
        body: TokenStream,
        wide_body: Option<TokenStream>,
    ) -> TokenStream {
        let wide = self.avx512.then_some(Wide::Tangent);
        self.variants(name, args, ret, body, wide, wide_body)
    }

    /// The function, its AVX-512 variant (if `wide`) on `wide_body` where given, else on `body`.
    fn variants(
        &self,
        name: &str,
        args: &[&str],
        ret: TokenStream,
        body: TokenStream,
        wide: Option<Wide>,
        wide_body: Option<TokenStream>,
    ) -> TokenStream {
        let rt = self.rt;
        let (n, nq, p) = (
            Literal::usize_unsuffixed(self.dof),
            Literal::usize_unsuffixed(self.nq),
            Literal::usize_unsuffixed(self.params),
        );
        let name = format_ident!("{}", name);
        let names: Vec<_> = args.iter().map(|a| format_ident!("{}", a)).collect();
        let params = names.iter().map(|a| match a.to_string().as_str() {
            "theta" => quote!(#a: &[f64; #p]),
            "q" => quote!(#a: &[f64; #nq]),
            _ => quote!(#a: &[f64; #n]),
        });
        let params = quote!(#(#params),*);
        let args = quote!(#(#names),*);
        // The wide variant's `Wide` is an `Arith` but no tangent: its functions take none.
        let (bound, wide_type, has_wide) = match wide {
            Some(Wide::Arith) => (
                quote!(#rt::__private::Arith),
                quote!(Wide),
                quote!(#rt::has_avx512()),
            ),
            Some(Wide::Tangent) => (
                quote!(#rt::__private::Tangent),
                quote!(Avx4Wide),
                quote!(#rt::__private::has_avx512_amd()),
            ),
            None => (quote!(#rt::__private::Tangent), quote!(), quote!()),
        };
        let generic = quote! {
            /// # Safety
            /// The CPU runs `T`'s instructions.
            #[inline(always)]
            unsafe fn body<T: #bound>(#params) -> #ret {
                #body
            }
        };
        if !self.avx2 {
            return quote! {
                fn #name(&self, #params) -> #ret {
                    #generic
                    // SAFETY: the native type's instructions are those the target enables.
                    unsafe { body::<#rt::__private::NativeTangent>(#args) }
                }
            };
        }
        let not_native = not_native();
        let wide = wide.map(|_| {
            // Its own body where it has one, inlined only into this variant.
            let (wide_generic, call) = match &wide_body {
                Some(b) => (
                    quote! {
                        #[cfg(target_arch = "x86_64")]
                        #[inline(always)]
                        unsafe fn body_wide<T: #bound>(#params) -> #ret {
                            #b
                        }
                    },
                    quote!(body_wide),
                ),
                None => (quote!(), quote!(body)),
            };
            quote! {
                #wide_generic
                #[cfg(target_arch = "x86_64")]
                #[target_feature(enable = "avx2,fma,avx512f,avx512vl")]
                unsafe fn body_avx512(#params) -> #ret {
                    // SAFETY: this variant runs only where the CPU has AVX-512.
                    unsafe { #call::<#rt::__private::#wide_type>(#args) }
                }
                #[cfg(target_arch = "x86_64")]
                if #has_wide {
                    // SAFETY: the CPU has AVX-512 (checked just above).
                    return unsafe { body_avx512(#args) };
                }
            }
        });
        quote! {
            fn #name(&self, #params) -> #ret {
                #generic
                #not_native
                #[target_feature(enable = "avx2,fma")]
                unsafe fn body_avx2(#params) -> #ret {
                    // SAFETY: this variant runs only where the CPU has AVX2.
                    unsafe { body::<#rt::__private::Avx4>(#args) }
                }
                #wide
                #not_native
                if #rt::has_avx2() {
                    // SAFETY: the CPU has AVX2 (checked just above).
                    return unsafe { body_avx2(#args) };
                }
                // SAFETY: the native type runs on any CPU of the target: the portable one, or
                // AVX2 where the target enables it (and the variant above is not compiled).
                unsafe { body::<#rt::__private::NativeTangent>(#args) }
            }
        }
    }
}

/// The type of a body's AVX-512 variant.
#[derive(Clone, Copy)]
pub(super) enum Wide {
    /// `Wide`: scalar arithmetic, for bodies without tangents (τ).
    Arith,
    /// `Avx4Wide`: the AVX2 code with 32 registers, for the bodies that spill most.
    Tangent,
}
