//! `thinning sweep plot DIR --x KEY --y KEY [--color COLUMN] --out FILE.png|svg`: the phase map
//! of a sweep's results ([`thinning::report::phase_map`]), drawn by [`thinning::report::phase_map_plot`].

use std::io::Write;
use std::path::PathBuf;

use clap::Args;
use thinning::report::phase_map::{PhaseMap, Selection};
use thinning::report::phase_map_plot::render_phase_map;
use thinning::report::results::Results;
use thinning::report::sweep_dir::{RESULTS_FILE, SWEEP_FILE};

use super::super::parse::{plot_target, PlotTarget};
use super::super::paths::{self, Named, Overwrite};
use super::super::CliError;
use super::load;

/// Arguments of `thinning sweep plot`.
#[derive(Debug, Args)]
pub(crate) struct PlotArgs {
    /// The sweep's directory (with sweep.toml and results.csv)
    #[arg(value_name = "DIR")]
    dir: PathBuf,
    /// Horizontal coordinate: an axis key, or a component of a list-valued one (film.stretch[0]);
    /// values written with a unit ("40 kPa") are their numbers in it, the unit in the label
    #[arg(long, value_name = "KEY")]
    x: String,
    /// Vertical coordinate, as --x
    #[arg(long, value_name = "KEY")]
    y: String,
    /// Colour by this column of results.csv: pattern_kind, mechanism, status, resolved (categories), a
    /// numeric column (with units also v_failure_kv, t_failure_s, ...), or a ratio of two (e_onset/e_c)
    #[arg(long, value_name = "COLUMN", default_value = "pattern_kind")]
    color: String,
    /// A logarithmic horizontal axis
    #[arg(long)]
    log_x: bool,
    /// A logarithmic vertical axis
    #[arg(long)]
    log_y: bool,
    /// The picture (.png or .svg)
    #[arg(long, value_name = "FILE.png|FILE.svg", value_parser = plot_target)]
    out: PlotTarget,
    #[command(flatten)]
    overwrite: Overwrite,
}

/// Run `thinning sweep plot`.
pub(crate) fn run(args: &PlotArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let file = args.dir.join(SWEEP_FILE);
    if !file.is_file() {
        return Err(CliError::Usage(format!(
            "'{}' is not a sweep's directory: it has no {SWEEP_FILE} (written by `thinning sweep`)",
            args.dir.display()
        )));
    }
    let results_path = args.dir.join(RESULTS_FILE);
    let outputs = [Named::new("--out", &args.out.path)];
    let inputs = [Named::new("the sweep", &file), Named::new("the results", &results_path)];
    paths::check_outputs(&outputs, &inputs, args.overwrite)?;
    let sweep = load(&file, None)?;
    let results = Results::read(&args.dir, &sweep)?;
    let selection = Selection {
        x: args.x.clone(),
        y: args.y.clone(),
        colour: args.color.clone(),
        log_x: args.log_x,
        log_y: args.log_y,
    };
    let map = PhaseMap::new(&sweep, &results, &selection)?;
    render_phase_map(&map, &args.out.path, args.out.format)?;
    writeln!(
        out,
        "wrote plot {} ({} runs, {} over {} x {})",
        args.out.path.display(),
        map.cells.len(),
        map.colour,
        args.x,
        args.y
    )?;
    Ok(())
}
