//! The Section V learner's layout on an adapter, and the kernel text it
//! generates from kernel.wgsl.
//!
//! An instance runs on one workgroup of `WG` invocations; invocation `lane`
//! holds `SLOTS = 256 / WG` slots of four consecutive features (slot `s`:
//! vec4 entry `q = s·WG + lane`, features `4q..4q+3`), so slot `s` spans
//! features `4·WG·s .. 4·WG·(s+1)` across the workgroup and the 1,024
//! padded features fill the `SLOTS` slots whatever `WG` is. The storage
//! layout (`vecs`, entry `q`) is therefore the same for every `WG`: the host
//! side does not change with the layout.
//!
//! - **`WG` = 8** is lavapipe's layout (one llvmpipe SIMD group: the
//!   measurements in docs/lavapipe.md).
//! - **`WG` = the adapter's subgroup size** is layout D of docs/gpu.md for
//!   hardware adapters: a warp (or wavefront) holds one instance with every
//!   lane working, and 256 / WG slots (8 on a 32-wide warp) keep its state
//!   in registers.
//!
//! Everything that depends on `WG` is written out (llvmpipe lowers indexed
//! private arrays to compare-and-select chains, and a written-out slot stays
//! a register on every compiler): the slot variables, their loads and
//! stores, each slot's activity test against the one to four tilings it
//! overlaps, and each tiling's candidate slots in the gather.
//!
//! **The gather.** The scalar part reads the weights of the 11 active
//! features from the invocations that own them: with [`Gather::Subgroup`]
//! by `subgroupShuffle` (the workgroup must lie in one subgroup: subgroups
//! of at least `WG`), with [`Gather::Workgroup`] through workgroup memory
//! and two barriers (any subgroup size). The second form exists so that a
//! hardware layout can run, and be checked bit for bit, on lavapipe, whose
//! subgroups have 8 invocations: `ACRL_WGPU_LAYOUT=32-workgroup` forces it.

use std::fmt::Write as _;

use super::kernel::KERNEL_WGSL;

/// How an instance's invocations read the active features' weights from
/// their owners.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Gather {
    /// `subgroupShuffle`: the workgroup must lie within one subgroup.
    Subgroup,
    /// Workgroup memory and two barriers per gather: any subgroup size.
    Workgroup,
}

/// A learner layout: `wg` invocations per instance, and how they gather.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct LearnerLayout {
    /// Invocations per instance (a power of two, 8 to 64).
    pub wg: u32,
    /// How the active features' weights are read.
    pub gather: Gather,
}

/// The environment variable that forces a layout: `auto`, or a width (`8`,
/// `16`, `32`, `64`) with `-workgroup` for the workgroup-memory gather.
pub const LAYOUT_VAR: &str = "ACRL_WGPU_LAYOUT";

/// The padded features of a vector (kernel.wgsl `4·NQ`).
const PADDED: u32 = 1024;
/// Tilings of the Section V tasks, and features per tiling.
const TILINGS: u32 = 10;
const TILES: u32 = 100;
/// The constant feature, last (tiles.wgsl `BIAS_FEATURE`).
const BIAS: u32 = TILINGS * TILES;

impl LearnerLayout {
    /// lavapipe's layout: 8 invocations, shuffles.
    pub const LAVAPIPE: Self = Self {
        wg: 8,
        gather: Gather::Subgroup,
    };

    /// The widths a layout may have.
    pub const WIDTHS: [u32; 4] = [8, 16, 32, 64];

    /// Slots per invocation.
    pub fn slots(self) -> u32 {
        PADDED / 4 / self.wg
    }

    /// Features per slot across the workgroup.
    pub fn slot_features(self) -> u32 {
        4 * self.wg
    }

    /// Its name, as [`LAYOUT_VAR`] takes it: `32`, `32-workgroup`.
    pub fn name(self) -> String {
        match self.gather {
            Gather::Subgroup => self.wg.to_string(),
            Gather::Workgroup => format!("{}-workgroup", self.wg),
        }
    }

    /// In words, for `acrl devices`.
    pub fn describe(self) -> String {
        format!(
            "{} invocations per instance, {} slots each, gather by {}",
            self.wg,
            self.slots(),
            match self.gather {
                Gather::Subgroup => "subgroup shuffles",
                Gather::Workgroup => "workgroup memory",
            }
        )
    }

    /// Parses a layout name (`8`, `32`, `32-workgroup`, …).
    pub fn parse(text: &str) -> Result<Self, String> {
        let (w, gather) = match text.strip_suffix("-workgroup") {
            Some(w) => (w, Gather::Workgroup),
            None => (text, Gather::Subgroup),
        };
        let wg: u32 = w
            .parse()
            .ok()
            .filter(|w| Self::WIDTHS.contains(w))
            .ok_or_else(|| {
                format!(
                    "{LAYOUT_VAR}=`{text}`: expected auto, or a width of 8, 16, 32 or 64, \
                     optionally followed by -workgroup (e.g. 32-workgroup)"
                )
            })?;
        Ok(Self { wg, gather })
    }

    /// The layout for an adapter whose subgroups have `min..=max`
    /// invocations (`None`: no subgroup operations) and that is (`cpu`) or
    /// is not a software adapter, under `forced` (the value of
    /// [`LAYOUT_VAR`], if set and not `auto`).
    ///
    /// Without `forced`: lavapipe's layout on a software adapter; on a
    /// hardware one, the smallest subgroup size the adapter may use (a
    /// workgroup then never spans subgroups), clamped to 8..=64. A forced
    /// shuffle layout wider than the smallest subgroup is refused.
    pub fn choose(
        subgroups: Option<(u32, u32)>,
        cpu: bool,
        forced: Option<&str>,
    ) -> Result<Self, String> {
        let layout = match forced {
            Some(text) => Self::parse(text)?,
            None if cpu => Self::LAVAPIPE,
            None => {
                let min = subgroups.map_or(8, |(min, _)| min);
                let wg = Self::WIDTHS
                    .iter()
                    .copied()
                    .filter(|&w| w <= min)
                    .max()
                    .unwrap_or(8);
                Self {
                    wg,
                    gather: Gather::Subgroup,
                }
            }
        };
        // Both forms declare the subgroup builtins; only shuffles need the size.
        let Some((min, _)) = subgroups else {
            return Err("the adapter offers no subgroup operations (use --backend cpu)".into());
        };
        if layout.gather == Gather::Subgroup && min < layout.wg {
            {
                return Err(format!(
                    "its subgroups may have {min} invocations; the layout {} needs at least {} \
                     (use --backend cpu{})",
                    layout.name(),
                    layout.wg,
                    if forced.is_some() {
                        format!(", or {LAYOUT_VAR}={}-workgroup", layout.wg)
                    } else {
                        String::new()
                    }
                ));
            }
        }
        Ok(layout)
    }

    /// The layout [`LAYOUT_VAR`] and the adapter give.
    pub fn for_adapter(info: &wgpu::AdapterInfo, subgroups: bool) -> Result<Self, String> {
        let forced = std::env::var(LAYOUT_VAR).ok();
        let forced = forced.as_deref().filter(|v| !v.is_empty() && *v != "auto");
        Self::choose(
            subgroups.then_some((info.subgroup_min_size, info.subgroup_max_size)),
            info.device_type == wgpu::DeviceType::Cpu,
            forced,
        )
    }

    /// The tilings (0..10; 10 is the constant feature) whose features slot
    /// `s` holds.
    pub fn slot_tilings(self, s: u32) -> Vec<u32> {
        let p = self.slot_features();
        let tiling_of = |f: u32| if f >= BIAS { TILINGS } else { f / TILES };
        let first = s * p;
        let last = (first + p - 1).min(BIAS);
        if first > BIAS {
            return Vec::new();
        }
        (tiling_of(first)..=tiling_of(last)).collect()
    }

    /// The features of tiling `k` (10: the constant feature).
    fn tiling_features(k: u32) -> (u32, u32) {
        if k < TILINGS {
            (k * TILES, k * TILES + TILES - 1)
        } else {
            (BIAS, BIAS)
        }
    }

    /// How many consecutive slots the gather picks a tiling's feature from:
    /// the most any tiling spans.
    pub fn candidates(self) -> u32 {
        let p = self.slot_features();
        (0..=TILINGS)
            .map(|k| {
                let (a, b) = Self::tiling_features(k);
                b / p - a / p + 1
            })
            .max()
            .expect("eleven tilings")
    }

    /// The first of tiling `k`'s candidate slots.
    pub fn tiling_base(self, k: u32) -> u32 {
        let (first, _) = Self::tiling_features(k);
        (first / self.slot_features()).min(self.slots() - self.candidates())
    }

    /// kernel.wgsl with this layout's code written in.
    pub fn kernel_source(self) -> String {
        let mut out = String::with_capacity(KERNEL_WGSL.len() + 8192);
        for line in KERNEL_WGSL.lines() {
            match line.strip_prefix("//@ ") {
                Some(name) => out.push_str(&self.section(name)),
                None => {
                    out.push_str(&line.replace("/*@ WG */8", &self.wg.to_string()));
                    out.push('\n');
                }
            }
        }
        out
    }

    fn section(self, name: &str) -> String {
        let mut s = String::new();
        let slots = 0..self.slots();
        match name {
            "CONSTS" => {
                let _ = writeln!(s, "const WG: u32 = {}u;", self.wg);
                let _ = writeln!(
                    s,
                    "// A feature's slot: f >> SLOT_SHIFT (4·WG features per slot)."
                );
                let _ = writeln!(
                    s,
                    "const SLOT_SHIFT: u32 = {}u;",
                    self.slot_features().trailing_zeros()
                );
            }
            "SLOT_VARS" => {
                for i in slots {
                    let _ = writeln!(s, "var<private> s{i}: Slot;");
                }
            }
            "PICKS" => self.picks(&mut s),
            "GATHER" => self.gather(&mut s),
            "ACTS" => {
                for n in 1..=4 {
                    let params: Vec<String> = (0..n).map(|i| format!("f{i}: u32")).collect();
                    let tests: Vec<String> =
                        (0..n).map(|i| format!("(f == vec4<u32>(f{i}))")).collect();
                    let _ = writeln!(
                        s,
                        "fn act{n}(s: u32, {}) -> vec4<bool> {{\n    let f = slot_features(s);\n    return {};\n}}",
                        params.join(", "),
                        tests.join(" | ")
                    );
                }
            }
            "LANE" => {
                let _ = writeln!(
                    s,
                    "    lane = {};",
                    match self.gather {
                        Gather::Subgroup => "sid",
                        Gather::Workgroup => "lid",
                    }
                );
            }
            "LOAD" => {
                for i in slots {
                    let _ = writeln!(s, "    s{i} = load_slot(a, {i}u);");
                }
            }
            "STORE" => {
                for i in slots {
                    let _ = writeln!(s, "    store_slot(a, {i}u, s{i});");
                }
            }
            "DENSE" => {
                for i in slots {
                    let ks = self.slot_tilings(i);
                    let xs: Vec<String> = ks.iter().map(|k| format!("x_cur[{k}]")).collect();
                    let _ = writeln!(
                        s,
                        "            s{i} = dense_update(s{i}, act{}({i}u, {}), c);",
                        ks.len(),
                        xs.join(", ")
                    );
                }
            }
            "RESTART" => {
                for i in slots {
                    let _ = writeln!(s, "        s{i} = traces_cleared(s{i});");
                }
            }
            other => panic!("kernel.wgsl names an unknown section `{other}`"),
        }
        s
    }

    /// pick5 and pickv over [`Self::candidates`] slots from `base`.
    fn picks(self, s: &mut String) {
        let n = self.candidates();
        let names: Vec<String> = (0..n).map(|i| format!("c{i}")).collect();
        // select(select(c0, c1, s == base + 1u), c2, s == base + 2u) …
        let chain = |field: &str| {
            let mut e = format!("c0{field}");
            for i in 1..n {
                e = format!("select({e}, c{i}{field}, s == base + {i}u)");
            }
            e
        };
        let slot_params: Vec<String> = names.iter().map(|c| format!("{c}: Slot")).collect();
        let _ = writeln!(
            s,
            "fn pick5(f: u32, base: u32, {}) -> Five {{\n    let s = f >> SLOT_SHIFT;\n    let j = f & 3u;",
            slot_params.join(", ")
        );
        for w in ["v", "um", "us", "wm", "ws"] {
            let _ = writeln!(s, "    let {w} = {};", chain(&format!(".{w}")));
        }
        let _ = writeln!(
            s,
            "    return Five(v[j], um[j], us[j], wm[j], ws[j]);\n}}\n"
        );
        let vec_params: Vec<String> = names.iter().map(|c| format!("{c}: vec4<f32>")).collect();
        let _ = writeln!(
            s,
            "fn pickv(f: u32, base: u32, {}) -> f32 {{\n    let s = f >> SLOT_SHIFT;\n    let v = {};\n    return v[f & 3u];\n}}",
            vec_params.join(", "),
            chain("")
        );
    }

    /// weights_at and v_at, by shuffles or through workgroup memory.
    fn gather(self, s: &mut String) {
        let n = self.candidates();
        let pick5 = |k: u32| {
            let b = self.tiling_base(k);
            let slots: Vec<String> = (b..b + n).map(|i| format!("s{i}")).collect();
            format!("pick5(x[{k}], {b}u, {})", slots.join(", "))
        };
        let pickv = |k: u32| {
            let b = self.tiling_base(k);
            let slots: Vec<String> = (b..b + n).map(|i| format!("s{i}.v")).collect();
            format!("pickv(x[{k}], {b}u, {})", slots.join(", "))
        };
        match self.gather {
            Gather::Subgroup => {
                let five: Vec<String> = (0..=TILINGS)
                    .map(|k| format!("        owned(x[{k}], {})", pick5(k)))
                    .collect();
                let v: Vec<String> = (0..=TILINGS)
                    .map(|k| format!("        owned_v(x[{k}], {})", pickv(k)))
                    .collect();
                let _ = writeln!(
                    s,
                    "fn weights_at(x: array<u32, 11>) -> array<Five, 11> {{\n    return array<Five, 11>(\n{}\n    );\n}}\n",
                    five.join(",\n")
                );
                let _ = writeln!(
                    s,
                    "fn v_at(x: array<u32, 11>) -> array<f32, 11> {{\n    return array<f32, 11>(\n{}\n    );\n}}",
                    v.join(",\n")
                );
            }
            Gather::Workgroup => {
                let _ = writeln!(
                    s,
                    "// Each feature's owner writes its candidate; every invocation reads\n\
                     // them all after a barrier; a second barrier keeps the next gather's\n\
                     // writes from overtaking these reads. Every invocation of an instance\n\
                     // runs the same scalar part, so all reach the same barriers.\n\
                     var<workgroup> gathered5: array<Five, 11>;\n\
                     var<workgroup> gathered_v: array<f32, 11>;\n"
                );
                // One gathering function: each tiling's candidate, written by
                // its owner into `array`, read back between two barriers.
                let mut gather_fn = |name: &str,
                                     ty: &str,
                                     array: &str,
                                     pick: &dyn Fn(u32) -> String,
                                     last: &str| {
                    let _ = writeln!(s, "fn {name}(x: array<u32, 11>) -> array<{ty}, 11> {{");
                    for k in 0..=TILINGS {
                        let _ = writeln!(
                            s,
                            "    let c{k} = {};\n    if (lane == owner(x[{k}])) {{ {array}[{k}] = c{k}; }}",
                            pick(k)
                        );
                    }
                    let _ = writeln!(
                        s,
                        "    workgroupBarrier();\n    let r = {array};\n    workgroupBarrier();\n    return r;\n}}{last}"
                    );
                };
                gather_fn("weights_at", "Five", "gathered5", &pick5, "\n");
                gather_fn("v_at", "f32", "gathered_v", &pickv, "");
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all_layouts() -> Vec<LearnerLayout> {
        LearnerLayout::WIDTHS
            .iter()
            .flat_map(|&wg| {
                [Gather::Subgroup, Gather::Workgroup].map(|gather| LearnerLayout { wg, gather })
            })
            .collect()
    }

    /// Feature by feature, against the definitions (slot of f: its entry
    /// f / 4 lies in slot (f / 4) / WG; tiling of f: f / 100, the constant
    /// feature 1000 its own): every feature's tiling is among its slot's,
    /// and every slot a tiling's features lie in is among its candidates.
    #[test]
    fn the_slots_and_candidates_cover_every_feature() {
        for l in all_layouts() {
            for f in 0..=BIAS {
                let slot = (f / 4) / l.wg;
                let tiling = if f == BIAS { TILINGS } else { f / TILES };
                assert!(
                    l.slot_tilings(slot).contains(&tiling),
                    "{l:?}: feature {f} (slot {slot}, tiling {tiling})"
                );
                let base = l.tiling_base(tiling);
                assert!(
                    (base..base + l.candidates()).contains(&slot),
                    "{l:?}: feature {f} of tiling {tiling} in slot {slot}, candidates from {base}"
                );
                assert!(base + l.candidates() <= l.slots());
            }
            // No slot names a tiling it holds no feature of.
            for s in 0..l.slots() {
                for k in l.slot_tilings(s) {
                    assert!(
                        (0..=BIAS).any(|f| (f / 4) / l.wg == s
                            && (if f == BIAS { TILINGS } else { f / TILES }) == k),
                        "{l:?}: slot {s} names tiling {k}"
                    );
                }
                assert!(l.slot_tilings(s).len() <= 4);
            }
        }
    }

    #[test]
    fn every_layout_compiles_to_spirv() {
        for l in all_layouts() {
            for v in super::super::kernel::LearnerVariant::ALL {
                super::super::spirv::wgsl_to_spirv("learner", &v.module(l), "main")
                    .unwrap_or_else(|e| panic!("{l:?} {v:?}: {e}"));
            }
        }
    }

    /// lavapipe's layout keeps today's shape: 32 slots, four candidates.
    #[test]
    fn the_lavapipe_layout_is_eight_wide() {
        let l = LearnerLayout::LAVAPIPE;
        assert_eq!((l.slots(), l.candidates()), (32, 4));
        let src = l.kernel_source();
        assert!(src.contains("@compute @workgroup_size(8, 1, 1)"));
        assert!(src.contains("s31 = dense_update(s31, act2(31u, x_cur[9], x_cur[10]), c);"));
        assert!(src.contains("s31 = traces_cleared(s31);"));
        assert!(!src.lines().any(|l| l.starts_with("//@")));
        assert!(!src.contains("(/*@ WG */"));
        let d = LearnerLayout {
            wg: 32,
            gather: Gather::Subgroup,
        };
        assert_eq!((d.slots(), d.candidates()), (8, 2));
        assert!(
            d.kernel_source()
                .contains("@compute @workgroup_size(32, 1, 1)")
        );
    }

    #[test]
    fn layouts_are_chosen_by_subgroup_size_and_forced_by_name() {
        let choose = LearnerLayout::choose;
        assert_eq!(
            choose(Some((8, 8)), true, None),
            Ok(LearnerLayout::LAVAPIPE)
        );
        let sub = |wg| LearnerLayout {
            wg,
            gather: Gather::Subgroup,
        };
        assert_eq!(choose(Some((32, 32)), false, None), Ok(sub(32)));
        assert_eq!(choose(Some((32, 64)), false, None), Ok(sub(32)));
        assert_eq!(choose(Some((64, 64)), false, None), Ok(sub(64)));
        assert_eq!(choose(Some((128, 128)), false, None), Ok(sub(64)));
        assert_eq!(choose(Some((8, 32)), false, None), Ok(sub(8)));
        assert_eq!(
            choose(Some((8, 8)), true, Some("32-workgroup")),
            Ok(LearnerLayout {
                wg: 32,
                gather: Gather::Workgroup
            })
        );
        let e = choose(Some((8, 8)), true, Some("32")).unwrap_err();
        assert!(
            e.contains("may have 8") && e.contains("32-workgroup"),
            "{e}"
        );
        assert!(
            choose(Some((4, 4)), false, None)
                .unwrap_err()
                .contains("may have 4")
        );
        assert!(
            choose(None, false, None)
                .unwrap_err()
                .contains("no subgroup")
        );
        assert!(choose(None, true, Some("32-workgroup")).is_err());
        for bad in ["12", "32-shared", "", "x"] {
            assert!(LearnerLayout::parse(bad).unwrap_err().contains(LAYOUT_VAR));
        }
        for l in all_layouts() {
            assert_eq!(LearnerLayout::parse(&l.name()), Ok(l));
        }
    }
}
