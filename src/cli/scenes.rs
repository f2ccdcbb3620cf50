//! `thinning scenes [show NAME]`: the built-in scenes ([`thinning::scene::BUILT_IN`]), listed one a
//! line with what each shows, or one scene's TOML text, exactly what `thinning run NAME` runs.

use std::io::Write;

use clap::{Args, Subcommand};
use thinning::scene::{built_in, BUILT_IN};

use super::CliError;

/// Arguments of `thinning scenes`.
#[derive(Debug, Args)]
pub(crate) struct ScenesArgs {
    #[command(subcommand)]
    show: Option<ScenesCommand>,
}

/// What to do with the built-in scenes (without a subcommand: list them).
#[derive(Debug, Subcommand)]
enum ScenesCommand {
    /// Print a built-in scene's TOML text, exactly what `thinning run NAME` runs.
    ///
    /// Save it to start a scene of your own: `thinning scenes show creasing-spots > my.toml`.
    Show {
        /// The scene's name, as `thinning scenes` lists it
        name: String,
    },
}

/// The built-in scenes' names, comma-separated (for messages).
pub(crate) fn names() -> String {
    BUILT_IN.iter().map(|s| s.name).collect::<Vec<_>>().join(", ")
}

/// Run `thinning scenes`.
pub(crate) fn run(args: &ScenesArgs, out: &mut dyn Write) -> Result<(), CliError> {
    match &args.show {
        None => {
            let width = BUILT_IN.iter().map(|s| s.name.len()).max().unwrap_or(0);
            for s in &BUILT_IN {
                writeln!(out, "{:<width$}  {}", s.name, s.description)?;
            }
        }
        Some(ScenesCommand::Show { name }) => {
            let text = built_in(name)
                .ok_or_else(|| CliError::Usage(format!("'{name}' is not a built-in scene (known: {})", names())))?;
            write!(out, "{text}")?;
        }
    }
    Ok(())
}
