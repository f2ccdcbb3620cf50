//! `thinning inspect REC.mcap [--json]`: what a recording holds and how its run ended, read in one
//! streaming pass (a file without its footer is read up to its last complete chunk).

use std::collections::BTreeMap;
use std::io::Write;
use std::path::PathBuf;

use clap::Args;
use thinning::io::units::Units;
use thinning::number::Num;
use thinning::record::{inspect, Inspection, RecordError, META_RANGE, META_RUN};

use super::run::Beside;
use super::CliError;

/// Arguments of `thinning inspect`.
#[derive(Debug, Args)]
pub(crate) struct InspectArgs {
    /// The recording
    recording: PathBuf,
    /// Print JSON instead of text
    #[arg(long)]
    json: bool,
}

fn range(r: Option<[f64; 2]>, digits: usize) -> String {
    r.map_or("-".to_string(), |[a, b]| {
        format!("{:.digits$} .. {:.digits$}", Num(a), Num(b))
    })
}

fn text(args: &InspectArgs, i: &Inspection, out: &mut dyn Write) -> Result<(), CliError> {
    let state = match (&i.corrupt, i.finished) {
        (Some(c), _) => format!(
            "CORRUPT at byte {}: {}; read up to there, {} outputs",
            c.offset, c.reason, i.outputs
        ),
        (None, true) if !i.thinning => format!("finished; not a thinning recording: no '{META_RUN}' metadata"),
        (None, true) => "finished".to_string(),
        (None, false) => format!(
            "UNFINISHED: {} (killed, or still being written); read up to the last complete chunk",
            i.unfinished_reason.as_deref().unwrap_or("no footer")
        ),
    };
    writeln!(out, "recording  {} ({state})", args.recording.display())?;
    let get = |k: &str| i.run.get(k).map_or("?", String::as_str);
    // numbers are stored exactly; shown rounded
    let rounded = |v: Option<&String>, digits: usize| match v.map(|s| s.parse::<f64>()) {
        Some(Ok(x)) => format!("{:.digits$}", Num(x)),
        Some(Err(_)) => v.cloned().unwrap_or_default(),
        None => "?".to_string(),
    };
    writeln!(
        out,
        "scene      {}  (thinning {}, grid {}, length {}, scheme {}, {}, seed {}, E_c {})",
        i.scene.as_deref().unwrap_or("?"),
        get("version"),
        get("grid"),
        get("length"),
        get("scheme"),
        get("step"),
        get("seed"),
        rounded(i.run.get("e_c"), 4)
    )?;
    let ended = match i.status.as_str() {
        "unknown" => format!("unknown: not a thinning recording (no '{META_RUN}' metadata)"),
        "unfinished" if i.corrupt.is_some() => "unknown: no end record before the damage".to_string(),
        "unfinished" => "unfinished: no end record (the run was killed, or is still running)".to_string(),
        status => {
            let reason = i.reason.as_deref().map_or(String::new(), |r| format!(": {r}"));
            let steps = i.end.get("steps").map_or("?", String::as_str);
            format!(
                "{status} at t = {}, {steps} steps{reason}",
                rounded(i.end.get("t_final"), 3)
            )
        }
    };
    writeln!(out, "ended      {ended}")?;
    let units = units(&i.run);
    verdict(&i.end, units, out)?;
    if let Some(u) = &units {
        writeln!(out, "units      {}", super::run::describe_units(u))?;
    }
    writeln!(out, "outputs    {}, t = {}", i.outputs, range(i.t_range, 3))?;
    writeln!(
        out,
        "E          {}  (E/E_c {})",
        range(i.e_range, 4),
        range(i.e_over_ec_range, 4)
    )?;
    writeln!(out, "topics")?;
    for t in &i.topics {
        let colours = match (t.metadata.get(META_RANGE[0]), t.metadata.get(META_RANGE[1])) {
            (Some(lo), Some(hi)) => format!("  lambda3 range {lo} .. {hi}"),
            _ => String::new(),
        };
        writeln!(
            out,
            "  {:<16} {:<18} {:<9} {:>6} messages{colours}",
            t.topic, t.schema, t.encoding, t.messages
        )?;
    }
    for a in &i.attachments {
        writeln!(out, "attachment {}  {}  {} bytes", a.name, a.media_type, a.bytes)?;
    }
    Ok(())
}

/// The failure verdict of an end record `end` (none before the end record or in a foreign file):
/// the failure line as the run printed it, the fold and the grid's resolution.
fn verdict(end: &BTreeMap<String, String>, units: Option<Units>, out: &mut dyn Write) -> Result<(), CliError> {
    let Some(mechanism) = end.get("mechanism") else {
        return Ok(());
    };
    let number = |key: &str| end.get(key).and_then(|v| v.parse::<f64>().ok());
    let at = number("e_failure").zip(number("t_failure"));
    writeln!(out, "failure    {}", super::run::failure(mechanism, at, Beside(units)))?;
    if let Some(e) = end.get("e_fold") {
        writeln!(out, "fold       E = {e}")?;
    }
    if let Some(resolved) = end.get("resolved") {
        let wavelength = number("fastest_wavelength").map_or("none".to_string(), |w| format!("{:.4}", Num(w)));
        let long = end.get("long_wave").map_or("?", String::as_str);
        writeln!(
            out,
            "grid       resolved {resolved} (fastest wavelength {wavelength}), long wave {long}"
        )?;
    }
    Ok(())
}

/// The units of a [`META_RUN`] record, if the scene had them.
fn units(run: &BTreeMap<String, String>) -> Option<Units> {
    let number = |key: &str| run.get(key).and_then(|v| v.parse::<f64>().ok());
    Units::new(
        number("mu_pa")?,
        number("thickness_m")?,
        number("eps_r")?,
        number("relaxation_time_s"),
    )
    .ok()
}

/// Run `thinning inspect`: what was read is printed; a corrupt file is then an error (exit 1).
pub(crate) fn run(args: &InspectArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let i = inspect(&args.recording)?;
    if args.json {
        writeln!(out, "{}", serde_json::to_string_pretty(&i)?)?;
    } else {
        text(args, &i, out)?;
    }
    match &i.corrupt {
        Some(c) => Err(RecordError::Corrupt {
            path: args.recording.clone(),
            offset: c.offset,
            reason: c.reason.clone(),
            outputs: i.outputs,
        }
        .into()),
        None => Ok(()),
    }
}
