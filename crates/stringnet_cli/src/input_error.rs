//! Bad input → one line on stderr naming the argument or field, exit status 2.

use std::fmt;
use std::process::ExitCode;

/// Input the user must fix (a bad argument, scenario field or file). Exit status 2.
#[derive(Debug)]
pub struct InputError(pub String);

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for InputError {}

impl From<stringnet_math::ParamError> for InputError {
    fn from(e: stringnet_math::ParamError) -> Self {
        Self(e.to_string())
    }
}

/// Prints `e` as one line; exit 2 for an [`InputError`] anywhere in its chain, 1 otherwise.
pub fn report(e: &anyhow::Error) -> ExitCode {
    let line = format!("{e:#}").replace('\n', " ");
    eprintln!("error: {line}");
    if e.chain().any(|c| c.downcast_ref::<InputError>().is_some()) {
        ExitCode::from(2)
    } else {
        ExitCode::from(1)
    }
}

/// Help and version go to stdout with status 0; every other parse error is one line, status 2.
pub fn report_clap(e: &clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    if matches!(
        e.kind(),
        ErrorKind::DisplayHelp
            | ErrorKind::DisplayVersion
            | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
    ) {
        // Printing help can only fail on a closed stdout; nothing useful to do then.
        let _ = e.print();
        return if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
            ExitCode::from(2)
        } else {
            ExitCode::SUCCESS
        };
    }
    // clap's message runs up to the first blank line (a missing argument's name is on the second
    // line); join it into one line and drop the usage and help hints that follow.
    let rendered = e.render().to_string();
    let message: Vec<&str> = rendered.lines().take_while(|l| !l.trim().is_empty()).map(str::trim).collect();
    let line = if message.is_empty() { "error: invalid arguments".to_owned() } else { message.join(" ") };
    eprintln!("{line}");
    ExitCode::from(2)
}
