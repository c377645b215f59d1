//! Every public kernel and step compiled twice, for the baseline and for AVX2
//! (`vjoint_kernel::dispatch`): the function keeps its signature and documentation, and its
//! body moves into a local type implementing `vjoint_kernel::dispatch::Body`, run through
//! `vjoint_kernel::dispatch::run`; its call of `vjoint_kernel::sincos_all` becomes the copy's
//! own, `isa.sincos_all` (four angles per instruction in the AVX2 copy):
//!
//! ```text
//! pub fn gravity(q: &[f64; N_REAL]) -> [f64; DOF] {
//!     struct Args<'a>(&'a [f64; N_REAL]);
//!     impl ::vjoint_kernel::dispatch::Body for Args<'_> {
//!         type Output = [f64; DOF];
//!         #[inline(always)]
//!         fn run(self, isa: ::vjoint_kernel::dispatch::Isa) -> [f64; DOF] {
//!             let Args(q) = self;
//!             let [(s2, c2), (s3, c3), (s23, c23)] = isa.sincos_all([q[1], q[2], t0]);
//!             // ... the kernel's operations, as before ...
//!         }
//!     }
//!     ::vjoint_kernel::dispatch::run(Args(q))
//! }
//! ```
//!
//! The generated code itself has no `unsafe`: the one unsafe call (of the AVX2 copy, behind
//! the CPU's answer) is `vjoint-kernel`'s. A batch entry point over a slice (`<kernel>_batch`)
//! is dispatched as well, for its gathering and scattering of the states; the lane kernel it
//! calls dispatches again (one load of an atomic and a branch, predicted).

use proc_macro2::{Delimiter, Group, Ident, Punct, Spacing, Span, TokenStream, TokenTree};
use quote::quote;

/// `file` with every public function dispatched. The file
/// is read as tokens (top-level `pub fn NAME(ARGS) -> OUTPUT { BODY }`, everything else kept
/// as it is). An error if a function's arguments are not plain `name: Type` (a generator bug,
/// reported as such by the caller).
pub(super) fn dispatch_all(file: TokenStream, kp: &TokenStream) -> Result<TokenStream, String> {
    let tokens: Vec<TokenTree> = file.into_iter().collect();
    let mut out = TokenStream::new();
    let mut i = 0;
    while i < tokens.len() {
        if let Some((f, next)) = public_fn(&tokens, i) {
            out.extend(dispatched(&f, kp)?);
            i = next;
        } else {
            out.extend([tokens[i].clone()]);
            i += 1;
        }
    }
    Ok(out)
}

/// A top-level `pub fn` as tokens.
struct PublicFn {
    name: String,
    /// `pub fn NAME(ARGS) -> OUTPUT`, as written.
    signature: TokenStream,
    /// The arguments' tokens.
    args: TokenStream,
    /// The return type (empty if none).
    output: TokenStream,
    body: TokenStream,
}

/// The `pub fn` starting at `tokens[i]` and the index after it, if one starts there.
fn public_fn(tokens: &[TokenTree], i: usize) -> Option<(PublicFn, usize)> {
    let is_ident =
        |t: Option<&TokenTree>, s: &str| matches!(t, Some(TokenTree::Ident(x)) if x == s);
    if !is_ident(tokens.get(i), "pub") || !is_ident(tokens.get(i + 1), "fn") {
        return None;
    }
    let Some(TokenTree::Ident(name)) = tokens.get(i + 2) else {
        return None;
    };
    let Some(TokenTree::Group(args)) = tokens.get(i + 3) else {
        return None;
    };
    if args.delimiter() != Delimiter::Parenthesis {
        return None;
    }
    // `-> OUTPUT` up to the body's brace group.
    let mut j = i + 4;
    let mut output = TokenStream::new();
    let body = loop {
        match tokens.get(j)? {
            TokenTree::Group(g) if g.delimiter() == Delimiter::Brace => break g.stream(),
            t => output.extend([t.clone()]),
        }
        j += 1;
    };
    let signature: TokenStream = tokens[i..j].iter().cloned().collect();
    let output: TokenStream = output.into_iter().skip(2).collect(); // the `-` `>` of `->`
    Some((
        PublicFn {
            name: name.to_string(),
            signature,
            args: args.stream(),
            output,
            body,
        },
        j + 1,
    ))
}

/// One function, dispatched (module documentation).
fn dispatched(f: &PublicFn, kp: &TokenStream) -> Result<TokenStream, String> {
    let bad = || format!("the arguments of `{}` are not `name: Type`", f.name);
    let lifetime = || -> TokenStream {
        [
            TokenTree::Punct(Punct::new('\'', Spacing::Joint)),
            TokenTree::Ident(Ident::new("a", Span::call_site())),
        ]
        .into_iter()
        .collect()
    };
    let mut names = Vec::new();
    let mut fields = Vec::new();
    let mut borrows = false;
    for arg in split_commas(f.args.clone()) {
        let mut arg = arg.into_iter();
        let (Some(TokenTree::Ident(name)), Some(TokenTree::Punct(colon))) =
            (arg.next(), arg.next())
        else {
            return Err(bad());
        };
        if colon.as_char() != ':' {
            return Err(bad());
        }
        let ty: Vec<TokenTree> = arg.collect();
        let field = match ty.first() {
            Some(TokenTree::Punct(p)) if p.as_char() == '&' => {
                borrows = true;
                let (amp, rest) = (&ty[0], &ty[1..]);
                let a = lifetime();
                quote!(#amp #a #(#rest)*)
            }
            Some(_) => quote!(#(#ty)*),
            None => return Err(bad()),
        };
        names.push(name);
        fields.push(field);
    }
    let (declared, used) = if borrows {
        (quote!(Args<'a>), quote!(Args<'_>))
    } else {
        (quote!(Args), quote!(Args))
    };
    let PublicFn {
        signature,
        output,
        body,
        ..
    } = f;
    let (body, sines) = route_sincos(body.clone(), kp);
    let isa = if sines { quote!(isa) } else { quote!(_isa) };
    let (output_ty, returns) = if output.is_empty() {
        (quote!(()), TokenStream::new())
    } else {
        (output.clone(), quote!(-> #output))
    };
    Ok(quote! {
        #signature {
            struct #declared(#(#fields),*);
            impl #kp::dispatch::Body for #used {
                type Output = #output_ty;
                #[inline(always)]
                fn run(self, #isa: #kp::dispatch::Isa) #returns {
                    let Args(#(#names),*) = self;
                    #body
                }
            }
            #kp::dispatch::run(Args(#(#names),*))
        }
    })
}

/// `body` with every call `KP::sincos_all(...)` made `isa.sincos_all(...)` and every
/// `lanes::sincos(...)` (the batch kernels') `isa.sincos_lanes(...)` (the copy's own,
/// `vjoint_kernel::dispatch::Isa`), and whether there was one.
fn route_sincos(body: TokenStream, kp: &TokenStream) -> (TokenStream, bool) {
    let mut all: Vec<String> = kp.clone().into_iter().map(|t| t.to_string()).collect();
    all.extend([":", ":", "sincos_all"].map(String::from));
    let lanes: Vec<String> = ["lanes", ":", ":", "sincos"].map(String::from).to_vec();
    let patterns = [
        (all, quote!(isa.sincos_all)),
        (lanes, quote!(isa.sincos_lanes)),
    ];
    fn walk(
        body: TokenStream,
        patterns: &[(Vec<String>, TokenStream)],
        found: &mut bool,
    ) -> TokenStream {
        let tokens: Vec<TokenTree> = body.into_iter().collect();
        let mut out = TokenStream::new();
        let mut i = 0;
        while i < tokens.len() {
            let hit = patterns.iter().find(|(pattern, _)| {
                tokens.len() - i >= pattern.len()
                    && tokens[i..i + pattern.len()]
                        .iter()
                        .zip(pattern)
                        .all(|(t, p)| !matches!(t, TokenTree::Group(_)) && t.to_string() == *p)
            });
            if let Some((pattern, call)) = hit {
                *found = true;
                out.extend(call.clone());
                i += pattern.len();
                continue;
            }
            match &tokens[i] {
                TokenTree::Group(g) => {
                    let mut inner = Group::new(g.delimiter(), walk(g.stream(), patterns, found));
                    inner.set_span(g.span());
                    out.extend([TokenTree::Group(inner)]);
                }
                t => out.extend([t.clone()]),
            }
            i += 1;
        }
        out
    }
    let mut found = false;
    let body = walk(body, &patterns, &mut found);
    (body, found)
}

/// `args` split at its top-level commas (a trailing comma ends no argument).
fn split_commas(args: TokenStream) -> Vec<TokenStream> {
    let mut parts = vec![TokenStream::new()];
    let mut depth = 0i32; // `<` ... `>` of a generic argument list
    for t in args {
        match &t {
            TokenTree::Punct(p) if p.as_char() == '<' => depth += 1,
            TokenTree::Punct(p) if p.as_char() == '>' => depth -= 1,
            TokenTree::Punct(p) if p.as_char() == ',' && depth == 0 => {
                parts.push(TokenStream::new());
                continue;
            }
            _ => {}
        }
        if let Some(last) = parts.last_mut() {
            last.extend([t]);
        }
    }
    parts.retain(|p| !p.is_empty());
    parts
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_function_keeps_its_signature_and_runs_its_body_through_dispatch() {
        let kp = quote!(::vjoint_kernel);
        let file = quote! {
            /// Docs.
            pub fn twice(q: &[f64; 2], out: &mut [f64; 2]) {
                out[0] = 2.0 * q[0];
            }
            /// Sines.
            pub fn sines(q: &[f64; 2]) -> f64 {
                let [(s1, c1), (s2, c2)] = ::vjoint_kernel::sincos_all([q[0], q[1]]);
                { ::vjoint_kernel::sincos_all([s1])[0].0 + c1 + s2 * c2 }
            }
            fn private() {}
        };
        let src = crate::expr::format_source(dispatch_all(file, &kp).unwrap()).unwrap();
        assert!(src.contains("/// Docs.\npub fn twice(q: &[f64; 2], out: &mut [f64; 2]) {"));
        assert!(
            src.contains("struct Args<'a>(&'a [f64; 2], &'a mut [f64; 2]);"),
            "{src}"
        );
        assert!(src.contains("type Output = ();"), "{src}");
        assert!(
            src.contains("fn run(self, _isa: ::vjoint_kernel::dispatch::Isa) {"),
            "{src}"
        );
        // The copy's own sines and cosines, also in a nested block; `isa` named where used.
        assert!(
            src.contains("fn run(self, isa: ::vjoint_kernel::dispatch::Isa) -> f64 {"),
            "{src}"
        );
        assert!(
            src.contains("= isa.sincos_all([q[0], q[1]]);") && src.contains("isa.sincos_all([s1])"),
            "{src}"
        );
        assert!(!src.contains("::vjoint_kernel::sincos_all"), "{src}");
        assert!(src.contains("let Args(q, out) = self;"), "{src}");
        assert!(
            src.contains("::vjoint_kernel::dispatch::run(Args(q, out))"),
            "{src}"
        );
        // The private helper is left as it was.
        assert!(src.contains("fn private() {}"), "{src}");
        // A generic argument's comma does not split it; `->` is read off the return type.
        let generic = quote! {
            pub fn step(input: &Input<N_REAL, DOF>, x: f64) -> Result<Out<DOF, 2>, Error> { todo!() }
        };
        let src = crate::expr::format_source(dispatch_all(generic, &kp).unwrap()).unwrap();
        assert!(
            src.contains("struct Args<'a>(&'a Input<N_REAL, DOF>, f64);"),
            "{src}"
        );
        assert!(
            src.contains("type Output = Result<Out<DOF, 2>, Error>;"),
            "{src}"
        );
    }
}
