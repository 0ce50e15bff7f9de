//! Replay of a tiles trace: the reference's coder (one joint group of
//! `tilings` tilings over all inputs, RLPark's layout) encodes each `obs`,
//! and the active indices are compared exactly, order included.

use std::io::BufRead;

use acrl_reference::Real;

use crate::Outcome;
use crate::compare::{FieldSet, Val};
use crate::header::TilesHeader;
use crate::reader::{Fields, LineReader, TraceError};
use crate::replay_agent::real;

/// Reads and checks one step line of a tiles trace (the checks of the
/// replay; also the trace writers' check before a line is written): `obs`
/// as read and in `R`, and the recorded indices `x`.
pub fn read_step<R: Real>(
    h: &TilesHeader,
    f: &Fields<'_>,
    obs: &mut Vec<f64>,
    obs_r: &mut Vec<R>,
    x: &mut Vec<u32>,
) -> Result<(), TraceError> {
    f.floats_into("obs", obs)?;
    if obs.len() != h.ranges.len() {
        return Err(f.err(
            "obs",
            format!(
                "{} entries, but the header has {} inputs",
                obs.len(),
                h.ranges.len()
            ),
        ));
    }
    obs_r.clear();
    for &o in obs.iter() {
        obs_r.push(real(f, "obs", o)?);
    }
    f.indices_into("x", h.n_features, x)
}

/// Replays every step after the header into `out`.
pub fn replay<R: Real, B: BufRead>(
    h: &TilesHeader,
    rd: &mut LineReader<B>,
    out: &mut Outcome,
) -> Result<(), TraceError> {
    let coder = h
        .coder::<R>()
        .map_err(|e| rd.error_at(1, format!("{e} (in {})", R::NAME)))?;
    out.fields = FieldSet::new(["x"]);
    let (mut obs, mut obs_r, mut theirs, mut ours) =
        (Vec::new(), Vec::<R>::new(), Vec::new(), Vec::new());
    while let Some((line, map)) = rd.next_object()? {
        let f = Fields::new(&map, rd.file(), line);
        read_step(h, &f, &mut obs, &mut obs_r, &mut theirs)?;
        if out.first_line == 0 {
            out.first_line = line;
        }
        out.last_line = line;
        coder.active_into(&obs_r, &mut ours);
        out.fields.at(0).exact(
            out.steps,
            line,
            Val::Indices(ours.clone()),
            Val::Indices(theirs.clone()),
        );
        out.steps += 1;
    }
    Ok(())
}
