use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = bodyschema::Cli::parse();
    match cli.run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {error}");
            ExitCode::FAILURE
        }
    }
}
