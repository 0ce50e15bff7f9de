//! Mutation schemata for acrl-reference: every mutant of the given files
//! written into one copy of the crate, each behind a run-time switch, so that
//! one build serves them all (`ACRL_MUTANT=ID` turns mutant ID on; 0 or unset:
//! none).
//!
//! Usage: `acrl-mutants SRC_DIR [--skip ID,...] [--first N] FILE...` rewrites
//! each FILE (relative to SRC_DIR, a crate's `src/`) in place, adds
//! `mutant.rs` and its `mod` line to the crate's `lib.rs`, and prints one
//! line per mutant:
//! `ID<TAB>FILE:LINE<TAB>FUNCTION<TAB>WHAT<TAB>START<TAB>END<TAB>SITE_START<TAB>SITE_END<TAB>PROBE<TAB>COPY_START<TAB>COPY_END`:
//! START..END is the byte range of the mutant's code in the rewritten FILE
//! and SITE_START..SITE_END its site's, then its function's probe id and
//! COPY_START..COPY_END, the range of that function's switched copy (so a
//! compile error there marks the mutant, every mutant of the site, or, for
//! an error elsewhere in the copy, such as a type the rewritten operands no
//! longer let rustc infer, every mutant of the function unviable: rerun with
//! `--skip`).
//! Ids start after N (`--first`, default 0), and a last line `#next<TAB>M`
//! gives the last id taken, so that several crates, each rewritten by its own
//! call with the previous call's M, number their mutants apart (each crate
//! gets its own copy of the switch, all reading the same `ACRL_MUTANT`).
//!
//! The mutations are cargo-mutants' kinds, on the code of functions outside
//! tests and const contexts: a binary operator replaced (`+` → `-`, `*`; `<`
//! → `==`, `>`, `<=`; `&&` → `||`; `+=` → `-=`, `*=`; …), a unary `-` or `!`
//! deleted, and a function's body replaced by a value of its return type
//! (`()`, `true`/`false`, `0`/`1`, `0.0`/`1.0`/`-1.0`, `R::ZERO`/`R::ONE`,
//! `None`). The source is edited as text at syn's spans, so everything not
//! mutated stays byte for byte as written.

use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::ops::Range;
use std::path::Path;

use proc_macro2::Span;
use quote::ToTokens;
use syn::visit::Visit;
use syn::{BinOp, Expr, ReturnType, Type, UnOp};

/// One mutation site: the source range it replaces and how.
#[derive(Debug)]
struct Site {
    range: Range<usize>,
    kind: Kind,
    function: String,
    line: usize,
}

#[derive(Debug)]
enum Kind {
    /// `left op right`, with the alternative operators.
    Binary {
        left: Range<usize>,
        right: Range<usize>,
        op: String,
        alts: Vec<&'static str>,
    },
    /// `op operand`, mutated by deleting `op`.
    Unary { operand: Range<usize>, op: String },
    /// A function body (its block), replaced by each value.
    Body { values: Vec<String> },
}

fn range(span: Span) -> Range<usize> {
    span.byte_range()
}

fn spanned(t: &impl ToTokens) -> Range<usize> {
    let mut tokens = t.to_token_stream().into_iter();
    let first = tokens.next().map(|t| t.span());
    let last = tokens.last().map(|t| t.span()).or(first);
    match (first, last) {
        (Some(a), Some(b)) => range(a).start..range(b).end,
        _ => 0..0,
    }
}

/// cargo-mutants' replacements for each binary operator.
fn binary_alts(op: &BinOp) -> Option<(&'static str, Vec<&'static str>)> {
    Some(match op {
        BinOp::Add(_) => ("+", vec!["-", "*"]),
        BinOp::Sub(_) => ("-", vec!["+", "/"]),
        BinOp::Mul(_) => ("*", vec!["+", "/"]),
        BinOp::Div(_) => ("/", vec!["%", "*"]),
        BinOp::Rem(_) => ("%", vec!["/", "+"]),
        BinOp::And(_) => ("&&", vec!["||"]),
        BinOp::Or(_) => ("||", vec!["&&"]),
        BinOp::BitXor(_) => ("^", vec!["|", "&"]),
        BinOp::BitAnd(_) => ("&", vec!["|", "^"]),
        BinOp::BitOr(_) => ("|", vec!["&", "^"]),
        BinOp::Shl(_) => ("<<", vec![">>"]),
        BinOp::Shr(_) => (">>", vec!["<<"]),
        BinOp::Eq(_) => ("==", vec!["!="]),
        BinOp::Ne(_) => ("!=", vec!["=="]),
        BinOp::Lt(_) => ("<", vec!["==", ">", "<="]),
        BinOp::Le(_) => ("<=", vec![">"]),
        BinOp::Gt(_) => (">", vec!["==", "<", ">="]),
        BinOp::Ge(_) => (">=", vec!["<"]),
        BinOp::AddAssign(_) => ("+=", vec!["-=", "*="]),
        BinOp::SubAssign(_) => ("-=", vec!["+=", "/="]),
        BinOp::MulAssign(_) => ("*=", vec!["+=", "/="]),
        BinOp::DivAssign(_) => ("/=", vec!["%=", "*="]),
        BinOp::RemAssign(_) => ("%=", vec!["/=", "+="]),
        BinOp::BitXorAssign(_) => ("^=", vec!["|=", "&="]),
        BinOp::BitAndAssign(_) => ("&=", vec!["|=", "^="]),
        BinOp::BitOrAssign(_) => ("|=", vec!["&=", "^="]),
        BinOp::ShlAssign(_) => ("<<=", vec![">>="]),
        BinOp::ShrAssign(_) => (">>=", vec!["<<="]),
        _ => return None,
    })
}

/// The values a body returning `ty` can be replaced by.
fn body_values(ty: &ReturnType) -> Vec<String> {
    let ReturnType::Type(_, ty) = ty else {
        return vec![String::new()];
    };
    let Type::Path(p) = &**ty else {
        return Vec::new();
    };
    let Some(last) = p.path.segments.last() else {
        return Vec::new();
    };
    let name = last.ident.to_string();
    let values: &[&str] = match name.as_str() {
        "bool" => &["true", "false"],
        "f32" | "f64" => &["0.0", "1.0", "-1.0"],
        "u8" | "u16" | "u32" | "u64" | "usize" => &["0", "1"],
        "i8" | "i16" | "i32" | "i64" | "isize" => &["0", "1", "-1"],
        "R" if p.path.segments.len() == 1 => &["R::ZERO", "R::ONE"],
        "Option" => &["None"],
        _ => &[],
    };
    values.iter().map(|v| (*v).to_owned()).collect()
}

fn is_test(attrs: &[syn::Attribute]) -> bool {
    attrs.iter().any(|a| {
        let text = a.to_token_stream().to_string();
        a.path().is_ident("test") || (a.path().is_ident("cfg") && text.contains("test"))
    })
}

/// Collects the sites of one file.
struct Collector {
    sites: Vec<Site>,
    function: Option<String>,
    /// The bodies (blocks) of the outermost functions, where sites can be.
    bodies: Vec<Range<usize>>,
}

impl Collector {
    fn add(&mut self, range: Range<usize>, kind: Kind, span: Span) {
        if let Some(function) = &self.function {
            self.sites.push(Site {
                range,
                kind,
                function: function.clone(),
                line: span.start().line,
            });
        }
    }

    fn function(
        &mut self,
        name: String,
        sig: &syn::Signature,
        block: &syn::Block,
        attrs: &[syn::Attribute],
    ) {
        if is_test(attrs) || sig.constness.is_some() {
            return;
        }
        if self.function.is_none() {
            self.bodies.push(range(block.brace_token.span.join()));
        }
        let outer = self.function.replace(name);
        let values = body_values(&sig.output);
        if !values.is_empty() {
            let span = block.brace_token.span.join();
            self.add(range(span), Kind::Body { values }, span);
        }
        self.visit_block(block);
        self.function = outer;
    }
}

impl<'ast> Visit<'ast> for Collector {
    fn visit_item_fn(&mut self, f: &'ast syn::ItemFn) {
        self.function(f.sig.ident.to_string(), &f.sig, &f.block, &f.attrs);
    }

    fn visit_impl_item_fn(&mut self, f: &'ast syn::ImplItemFn) {
        self.function(f.sig.ident.to_string(), &f.sig, &f.block, &f.attrs);
    }

    fn visit_trait_item_fn(&mut self, f: &'ast syn::TraitItemFn) {
        if let Some(block) = &f.default {
            self.function(f.sig.ident.to_string(), &f.sig, block, &f.attrs);
        }
    }

    fn visit_item_mod(&mut self, m: &'ast syn::ItemMod) {
        if !is_test(&m.attrs) {
            syn::visit::visit_item_mod(self, m);
        }
    }

    // Const contexts: no run-time switch there.
    fn visit_item_const(&mut self, _: &'ast syn::ItemConst) {}
    fn visit_item_static(&mut self, _: &'ast syn::ItemStatic) {}
    fn visit_impl_item_const(&mut self, _: &'ast syn::ImplItemConst) {}
    fn visit_type(&mut self, _: &'ast syn::Type) {}
    fn visit_pat(&mut self, _: &'ast syn::Pat) {}
    fn visit_generic_argument(&mut self, _: &'ast syn::GenericArgument) {}
    fn visit_expr_const(&mut self, _: &'ast syn::ExprConst) {}
    fn visit_attribute(&mut self, _: &'ast syn::Attribute) {}

    fn visit_expr_repeat(&mut self, e: &'ast syn::ExprRepeat) {
        self.visit_expr(&e.expr);
    }

    fn visit_expr_binary(&mut self, e: &'ast syn::ExprBinary) {
        if let Some((op, alts)) = binary_alts(&e.op) {
            let span = e.op.to_token_stream().into_iter().next().unwrap().span();
            self.add(
                spanned(e),
                Kind::Binary {
                    left: spanned(&*e.left),
                    right: spanned(&*e.right),
                    op: op.to_owned(),
                    alts,
                },
                span,
            );
        }
        syn::visit::visit_expr_binary(self, e);
    }

    fn visit_expr_unary(&mut self, e: &'ast syn::ExprUnary) {
        let op = match e.op {
            UnOp::Neg(_) => "-",
            UnOp::Not(_) => "!",
            _ => "",
        };
        if !op.is_empty() {
            let span = e.op.to_token_stream().into_iter().next().unwrap().span();
            self.add(
                spanned(e),
                Kind::Unary {
                    operand: spanned(&*e.expr),
                    op: op.to_owned(),
                },
                span,
            );
        }
        syn::visit::visit_expr_unary(self, e);
    }

    fn visit_expr(&mut self, e: &'ast Expr) {
        syn::visit::visit_expr(self, e);
    }
}

/// An operand rendered apart, with the mutants and wrappers it recorded.
struct Operand {
    text: String,
    mutants: Range<usize>,
    wrappers: Range<usize>,
}

/// One mutant: its site and which of the site's alternatives.
struct Mutant {
    id: u32,
    what: String,
    code: Range<usize>,
    /// The id of its function's probe: no mutant, but the function's
    /// switched copy runs (its cost, for fair timeouts).
    probe: u32,
}

/// Renders `src[range]` with every site inside it mutated.
struct Renderer<'a> {
    src: &'a str,
    sites: &'a [Site],
    next_id: u32,
    skip: &'a BTreeSet<u32>,
    mutants: Vec<(usize, Mutant)>,
    /// Each rendered site's whole text, for errors outside its alternatives.
    wrappers: Vec<(usize, Range<usize>)>,
    /// The probe id of the function being rendered.
    probe: u32,
    /// Each function's switched copy in the rewritten file, by probe id.
    copies: Vec<(u32, Range<usize>)>,
}

impl Renderer<'_> {
    /// The whole file: each function body that holds sites becomes
    /// `{ if within(PROBE, LAST) { return cold(move || SWITCHED); } ORIGINAL }`,
    /// so that the original code, its size and so its inlining unchanged,
    /// runs unless the active mutant is this function's; the switched copy
    /// runs in a closure that is never inlined. The coverage run records the
    /// function reached. `PROBE` is an id of its own with no mutant.
    fn file(&mut self, bodies: &[Range<usize>], out: &mut String) {
        let mut bodies = bodies.to_vec();
        bodies.sort_by_key(|b| b.start);
        let mut at = 0;
        for body in bodies {
            out.push_str(&self.src[at..body.start]);
            at = body.end;
            let original = &self.src[body.clone()];
            let probe = self.take_id();
            self.probe = probe;
            let recorded = self.mutants.len();
            let switched = self.operand(body);
            let last = self.next_id;
            // No sites, or every mutant skipped: the original alone.
            if last == probe || self.mutants.len() == recorded {
                out.push_str(original);
                continue;
            }
            let _ = write!(
                out,
                "{{ if crate::mutant::within({probe}, {last}) {{ return crate::mutant::cold(move || "
            );
            let copy = out.len();
            self.place(&switched, out);
            self.copies.push((probe, copy..out.len()));
            let _ = write!(out, "); }} {original} }}");
        }
        out.push_str(&self.src[at..]);
    }

    /// The outermost sites within `r` (`exclude`: the site whose own range
    /// `r` is, when rendering that site's inside).
    fn children(&self, r: &Range<usize>, exclude: Option<usize>) -> Vec<usize> {
        let within = |s: &Range<usize>, r: &Range<usize>| r.start <= s.start && s.end <= r.end;
        let candidates: Vec<usize> = (0..self.sites.len())
            .filter(|&i| Some(i) != exclude && within(&self.sites[i].range, r))
            .collect();
        candidates
            .iter()
            .copied()
            .filter(|&i| {
                !candidates
                    .iter()
                    .any(|&j| j != i && within(&self.sites[i].range, &self.sites[j].range))
            })
            .collect()
    }

    /// `src[r]`, its sites rendered.
    fn plain(&mut self, r: Range<usize>, exclude: Option<usize>, out: &mut String) {
        let mut kids = self.children(&r, exclude);
        kids.sort_by_key(|&i| self.sites[i].range.start);
        let mut at = r.start;
        for i in kids {
            let s = self.sites[i].range.clone();
            if s.start < at {
                continue;
            }
            out.push_str(&self.src[at..s.start]);
            self.site(i, out);
            at = s.end;
        }
        out.push_str(&self.src[at..r.end]);
    }

    /// Renders operand `r` on its own, remembering which mutants and
    /// wrappers it recorded (their ranges are relative to the returned text
    /// until [`Renderer::place`] puts it somewhere).
    fn operand(&mut self, r: Range<usize>) -> Operand {
        let marks = (self.mutants.len(), self.wrappers.len());
        let mut text = String::new();
        self.plain(r, None, &mut text);
        Operand {
            text,
            mutants: marks.0..self.mutants.len(),
            wrappers: marks.1..self.wrappers.len(),
        }
    }

    /// Appends `x` to `out`, shifting its recorded ranges to where it lands.
    fn place(&mut self, x: &Operand, out: &mut String) {
        let at = out.len();
        for (_, m) in &mut self.mutants[x.mutants.clone()] {
            m.code = m.code.start + at..m.code.end + at;
        }
        for (_, w) in &mut self.wrappers[x.wrappers.clone()] {
            *w = w.start + at..w.end + at;
        }
        out.push_str(&x.text);
    }

    fn take_id(&mut self) -> u32 {
        self.next_id += 1;
        self.next_id
    }

    /// `if on(id) { code } JOINT` for each alternative (`code`, described
    /// by `what`) of site `i`, recorded as its mutants; skipped ids are left
    /// out.
    fn alternatives(&mut self, i: usize, alts: &[(String, String)], joint: &str, out: &mut String) {
        for (what, code) in alts {
            let id = self.take_id();
            if self.skip.contains(&id) {
                continue;
            }
            let _ = write!(out, "if crate::mutant::on({id}) {{ ");
            let start = out.len();
            out.push_str(code);
            self.record(i, id, what.clone(), start..out.len());
            out.push_str(joint);
        }
    }

    /// `if on(id1) { alt1 } else if … else { original }`.
    fn chain(&mut self, i: usize, alts: &[(String, String)], original: &str, out: &mut String) {
        self.alternatives(i, alts, " } else ", out);
        let _ = write!(out, "{{ {original} }}");
    }

    /// Site `i`, rendered with its alternatives behind switches. Operands
    /// are evaluated once, in their order, and bound (arithmetic: by value,
    /// numbers being `Copy`; comparisons: by reference); `&&`, `||` keep
    /// their short circuit by repeating the operands.
    fn site(&mut self, i: usize, out: &mut String) {
        let site = &self.sites[i];
        let whole = site.range.clone();
        let wrapper_start = out.len();
        match &site.kind {
            Kind::Binary {
                left,
                right,
                op,
                alts,
            } => {
                let (left, right, op, alts) =
                    (left.clone(), right.clone(), op.clone(), alts.clone());
                let l = self.operand(left);
                let r = self.operand(right);
                let describe = |alt: &str| format!("replace {op} with {alt}");
                let bind = |alts: &[&str], l: &str, r: &str| -> Vec<(String, String)> {
                    alts.iter()
                        .map(|a| (describe(a), format!("{l} {a} {r}")))
                        .collect()
                };
                if op == "&&" || op == "||" {
                    // The operands' own mutants are recorded at their first
                    // copy, in the original branch.
                    out.push('(');
                    let alts = bind(&alts, &format!("({})", l.text), &format!("({})", r.text));
                    self.alternatives(i, &alts, " } else ", out);
                    out.push_str("{ (");
                    self.place(&l, out);
                    let _ = write!(out, ") {op} (");
                    self.place(&r, out);
                    out.push_str(") })");
                } else if op.ends_with('=') && !matches!(op.as_str(), "==" | "!=" | "<=" | ">=") {
                    out.push_str("{ let __r = ");
                    self.place(&r, out);
                    out.push_str("; let __p = &mut ");
                    self.place(&l, out);
                    out.push_str("; ");
                    self.chain(
                        i,
                        &bind(&alts, "*__p", "__r"),
                        &format!("*__p {op} __r"),
                        out,
                    );
                    out.push_str(" }");
                } else if matches!(op.as_str(), "==" | "!=" | "<" | "<=" | ">" | ">=") {
                    out.push_str("(match (&(");
                    self.place(&l, out);
                    out.push_str("), &(");
                    self.place(&r, out);
                    out.push_str(")) { (__l, __r) => ");
                    self.chain(
                        i,
                        &bind(&alts, "*__l", "*__r"),
                        &format!("*__l {op} *__r"),
                        out,
                    );
                    out.push_str(" })");
                } else {
                    out.push_str("(match (");
                    self.place(&l, out);
                    out.push_str(", ");
                    self.place(&r, out);
                    out.push_str(") { (__l, __r) => ");
                    self.chain(i, &bind(&alts, "__l", "__r"), &format!("__l {op} __r"), out);
                    out.push_str(" })");
                }
            }
            Kind::Unary { operand, op } => {
                let (operand, op) = (operand.clone(), op.clone());
                let x = self.operand(operand);
                out.push_str("(match ");
                self.place(&x, out);
                out.push_str(" { __x => ");
                self.chain(
                    i,
                    &[(format!("delete {op}"), "__x".into())],
                    &format!("{op}__x"),
                    out,
                );
                out.push_str(" })");
            }
            Kind::Body { values } => {
                let alts: Vec<(String, String)> = values
                    .iter()
                    .map(|v| {
                        let what = if v.is_empty() {
                            "replace body with ()".to_owned()
                        } else {
                            format!("replace body with {v}")
                        };
                        (what, format!("return {v};"))
                    })
                    .collect();
                out.push_str("{ ");
                self.alternatives(i, &alts, " } ", out);
                self.plain(whole, Some(i), out);
                out.push_str(" }");
            }
        }
        self.wrappers.push((i, wrapper_start..out.len()));
    }

    fn record(&mut self, site: usize, id: u32, what: String, code: Range<usize>) {
        let probe = self.probe;
        self.mutants.push((
            site,
            Mutant {
                id,
                what,
                code,
                probe,
            },
        ));
    }
}

const SWITCH: &str = r#"//! The mutation switch of `scripts/mutants.sh` (generated; never committed).
//!
//! `ACRL_MUTANT=ID` turns mutant ID on (0 or unset: none); a function's
//! probe id runs its switched copy with no mutant on.
//! `ACRL_MUTANT=coverage` turns none on but appends the ids of each function
//! to the file `ACRL_MUTANT_COVERAGE` names, the first time it is called.

use std::io::Write;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU32, AtomicU64, Ordering};

const UNSET: u32 = u32::MAX;
const COVERAGE: u32 = u32::MAX - 1;
static ACTIVE: AtomicU32 = AtomicU32::new(UNSET);
static SEEN: [AtomicU64; 1024] = [const { AtomicU64::new(0) }; 1024];
static LOG: Mutex<()> = Mutex::new(());

#[cold]
#[inline(never)]
fn init() -> u32 {
    let active = match std::env::var("ACRL_MUTANT").as_deref() {
        Ok("coverage") => COVERAGE,
        Ok(v) => v.parse().unwrap_or(0),
        Err(_) => 0,
    };
    ACTIVE.store(active, Ordering::Relaxed);
    active
}

#[inline(always)]
fn active() -> u32 {
    match ACTIVE.load(Ordering::Relaxed) {
        UNSET => init(),
        a => a,
    }
}

/// Whether mutant `id` is the one `ACRL_MUTANT` names.
#[inline(always)]
pub fn on(id: u32) -> bool {
    active() == id
}

/// Whether the active mutant is one of `probe..=last` (one function's);
/// in the coverage run, records the function reached and answers no.
#[inline(always)]
pub fn within(probe: u32, last: u32) -> bool {
    let a = active();
    if a == COVERAGE {
        let (word, bit) = ((probe / 64) as usize % SEEN.len(), 1u64 << (probe % 64));
        if SEEN[word].load(Ordering::Relaxed) & bit == 0 {
            reached(probe, last);
        }
        return false;
    }
    a.wrapping_sub(probe) <= last - probe
}

/// Runs a function's switched copy, out of line: inlined, it would double
/// the size of the function it guards and so change what LLVM inlines and
/// vectorises in every run.
#[cold]
#[inline(never)]
pub fn cold<T>(f: impl FnOnce() -> T) -> T {
    f()
}

#[cold]
#[inline(never)]
fn reached(probe: u32, last: u32) {
    let (word, bit) = ((probe / 64) as usize % SEEN.len(), 1u64 << (probe % 64));
    if SEEN[word].load(Ordering::Relaxed) & bit != 0 || SEEN[word].fetch_or(bit, Ordering::Relaxed) & bit != 0 {
        return;
    }
    let _guard = LOG.lock().unwrap_or_else(|e| e.into_inner());
    if let Ok(path) = std::env::var("ACRL_MUTANT_COVERAGE")
        && let Ok(mut f) = std::fs::OpenOptions::new().create(true).append(true).open(path)
    {
        for id in probe..=last {
            let _ = writeln!(f, "{id}");
        }
    }
}
"#;

fn main() {
    let mut args = std::env::args().skip(1);
    let src_dir = args
        .next()
        .expect("usage: acrl-mutants SRC_DIR [--skip IDS] [--first N] FILE...");
    let src_dir = Path::new(&src_dir);
    let mut skip = BTreeSet::new();
    let mut files = Vec::new();
    let mut next_id = 0;
    while let Some(a) = args.next() {
        if a == "--first" {
            next_id = args.next().and_then(|n| n.parse().ok()).expect("--first N");
            continue;
        }
        if a == "--skip" {
            let list = args.next().expect("--skip IDS");
            skip.extend(
                list.split(',')
                    .filter(|s| !s.is_empty())
                    .map(|s| s.parse::<u32>().expect("an id")),
            );
        } else {
            files.push(a);
        }
    }
    let mut table = String::new();
    for file in &files {
        let path = src_dir.join(file);
        let src =
            std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let ast = syn::parse_file(&src).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let mut c = Collector {
            sites: Vec::new(),
            function: None,
            bodies: Vec::new(),
        };
        c.visit_file(&ast);
        // Outer sites first, so ids follow the source order.
        c.sites
            .sort_by_key(|s| (s.range.start, std::cmp::Reverse(s.range.end)));
        let mut r = Renderer {
            src: &src,
            sites: &c.sites,
            next_id,
            skip: &skip,
            mutants: Vec::new(),
            wrappers: Vec::new(),
            probe: 0,
            copies: Vec::new(),
        };
        let mut out = String::new();
        r.file(&c.bodies, &mut out);
        next_id = r.next_id;
        let wrappers = r.wrappers;
        let copies = r.copies;
        let copy_of = |probe: u32| {
            copies
                .iter()
                .find(|(p, _)| *p == probe)
                .map_or(0..0, |(_, c)| c.clone())
        };
        let mut mutants = r.mutants;
        mutants.sort_by_key(|(_, m)| m.id);
        // Each mutant's site's whole text, for errors in the shared parts.
        let site_of = |site: usize| {
            wrappers
                .iter()
                .find(|(s, _)| *s == site)
                .map_or(0..0, |(_, w)| w.clone())
        };
        for (site, m) in mutants {
            let s = &c.sites[site];
            let _ = writeln!(
                table,
                "{}\t{file}:{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}",
                m.id,
                s.line,
                s.function,
                m.what,
                m.code.start,
                m.code.end,
                site_of(site).start,
                site_of(site).end,
                m.probe,
                copy_of(m.probe).start,
                copy_of(m.probe).end
            );
        }
        std::fs::write(&path, out).unwrap();
    }
    std::fs::write(src_dir.join("mutant.rs"), SWITCH).unwrap();
    let lib = src_dir.join("lib.rs");
    let mut text = std::fs::read_to_string(&lib).unwrap();
    if !text.contains("pub mod mutant;") {
        text.push_str("\n#[doc(hidden)]\npub mod mutant;\n");
        std::fs::write(&lib, text).unwrap();
    }
    print!("{table}");
    println!("#next\t{next_id}");
}
