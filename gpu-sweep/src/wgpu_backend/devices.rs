//! `acrl devices`: every Vulkan adapter and the guarantee the wgpu backend
//! gives on it.

use super::context::{self, GpuContext, NO_ADAPTER_HINT};
use crate::backend::Guarantee;

/// One adapter as `acrl devices` lists it.
#[derive(Clone, Debug)]
pub struct AdapterReport {
    /// The adapter's name.
    pub name: String,
    /// Its device type (Cpu, DiscreteGpu, …).
    pub device_type: String,
    /// Driver name and version.
    pub driver: String,
    /// Whether it is wgpu's fallback adapter (`--adapter fallback`).
    pub fallback: bool,
    /// Whether it offers SPIR-V passthrough.
    pub passthrough: bool,
    /// Its subgroup sizes (min, max), or `None` without subgroup operations.
    pub subgroups: Option<(u32, u32)>,
    /// The Section V learner's layout there (`ACRL_WGPU_LAYOUT` applied), or
    /// why the learner cannot run.
    pub layout: Result<super::learner_layout::LearnerLayout, String>,
    /// The backend's promise on it, or why it could not be determined.
    pub guarantee: Result<Guarantee, String>,
    /// The self-check, check by check (run with or without passthrough).
    pub checks: Vec<super::probe::CheckResult>,
}

/// Every Vulkan adapter, with its guarantee (a device is created on each and
/// the self-check run where passthrough exists).
pub fn reports() -> Vec<AdapterReport> {
    let fallback = context::pick_adapter(&context::AdapterChoice::Fallback).map(|a| a.get_info());
    context::adapters()
        .into_iter()
        .map(|adapter| {
            let info = adapter.get_info();
            let layout = super::learner_layout::LearnerLayout::for_adapter(
                &info,
                adapter.features().contains(wgpu::Features::SUBGROUP),
            );
            let mut checks = Vec::new();
            let guarantee = GpuContext::on(&adapter).and_then(|ctx| {
                checks = super::probe::self_check_report(&ctx)?;
                Ok(super::guarantee_from(&ctx, &checks))
            });
            AdapterReport {
                fallback: fallback
                    .as_ref()
                    .is_some_and(|f| f.name == info.name && f.device == info.device),
                name: info.name,
                device_type: format!("{:?}", info.device_type),
                driver: format!("{} {}", info.driver, info.driver_info),
                passthrough: context::has_passthrough(&adapter),
                subgroups: adapter
                    .features()
                    .contains(wgpu::Features::SUBGROUP)
                    .then_some((info.subgroup_min_size, info.subgroup_max_size)),
                layout,
                guarantee,
                checks,
            }
        })
        .collect()
}

/// The text `acrl devices` prints for `reports`.
pub fn render(reports: &[AdapterReport]) -> String {
    use std::fmt::Write as _;
    if reports.is_empty() {
        return format!("{NO_ADAPTER_HINT}\n");
    }
    let mut s = String::new();
    for (i, r) in reports.iter().enumerate() {
        let _ = writeln!(
            s,
            "[{i}] {}{}\n    type: {}, driver: {}\n    SPIR-V passthrough: {}\n    subgroups: {}\n    guarantee: {}",
            r.name,
            if r.fallback {
                "  (fallback adapter: --adapter fallback)"
            } else {
                ""
            },
            r.device_type,
            r.driver.trim(),
            if r.passthrough { "yes" } else { "no" },
            subgroup_text(r.subgroups, &r.layout),
            match &r.guarantee {
                Ok(Guarantee::BitExact) =>
                    "bit-exact (passthrough with NoContraction; self-check equal to the reference)"
                        .to_string(),
                Ok(Guarantee::Measured) =>
                    if r.checks.iter().any(|c| c.difference.is_some()) {
                        "measured (the self-check differs from the reference: the sweep reports the largest ULP difference from the CPU backend)".to_string()
                    } else {
                        "measured (no passthrough, or ACRL_WGPU_NO_PASSTHROUGH=1: the sweep reports the largest ULP difference from the CPU backend)".to_string()
                    },
                Err(e) => format!("unavailable ({e})"),
            }
        );
        if !r.checks.is_empty() {
            let _ = writeln!(s, "    self-check:");
        }
        for c in &r.checks {
            let _ = match &c.difference {
                None => writeln!(s, "      {}: equal", c.name),
                Some(d) => writeln!(s, "      {}: differs ({d})", c.name),
            };
        }
    }
    s
}

/// The subgroups line: the sizes, and the Section V learner's layout or why
/// it cannot run.
fn subgroup_text(
    subgroups: Option<(u32, u32)>,
    layout: &Result<super::learner_layout::LearnerLayout, String>,
) -> String {
    let sizes = match subgroups {
        None => "none".to_string(),
        Some((min, max)) if min == max => format!("{min} invocations"),
        Some((min, max)) => format!("{min}–{max} invocations"),
    };
    match layout {
        Ok(l) => format!(
            "{sizes} (the pendulum and mountain-car learner runs: layout {}, {})",
            l.name(),
            l.describe()
        ),
        Err(why) => format!("{sizes}: pendulum and mountain car cannot run here ({why})"),
    }
}

/// `acrl devices`: prints the adapters; an error when there are none.
pub fn main() -> Result<(), String> {
    let reports = reports();
    print!("{}", render(&reports));
    if reports.is_empty() {
        Err(NO_ADAPTER_HINT.to_string())
    } else {
        Ok(())
    }
}
