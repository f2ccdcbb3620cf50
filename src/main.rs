//! The `thinning` binary: parse the command line, run it, map errors to exit codes
//! (0 success, 1 runtime failure, 2 bad input; one line on stderr for each failure; 128 + the
//! signal for a run stopped by one). Standard output closed by its reader is success.

mod cli;

use std::io::Write;
use std::process::ExitCode;

use clap::FromArgMatches;

fn main() -> ExitCode {
    cli::cap_threads();
    let args = match cli::command()
        .try_get_matches()
        .and_then(|m| cli::Cli::from_arg_matches(&m))
    {
        Ok(args) => args,
        Err(err) => return cli::report_parse_error(err),
    };
    let mut stdout = std::io::stdout().lock();
    match cli::run(args, &mut stdout) {
        Ok(code) => ExitCode::from(code),
        // a reader that stopped early (`| head`) has what it wanted
        Err(err) if err.is_broken_pipe() => ExitCode::SUCCESS,
        Err(err) => {
            let mut stderr = std::io::stderr().lock();
            for e in err.each() {
                let _ = writeln!(stderr, "error: {e}");
            }
            ExitCode::from(err.exit_code())
        }
    }
}
