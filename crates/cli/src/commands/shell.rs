//! `completions` and `man`: the shell completion scripts and the manual page, both generated
//! from the clap definition (`cli.rs`), so that they name every flag the command takes.

use std::io;

use anyhow::{Context, Result};
use clap::CommandFactory;
use clap_mangen::Man;
use clap_mangen::roff::Roff;

use super::print;
use crate::cli::{Cli, CompletionsArgs};

/// The command's name, as installed.
const NAME: &str = "stewart-sweep";

/// Print the completion script of `args.shell`.
pub(crate) fn completions(args: &CompletionsArgs) -> Result<()> {
    let mut cmd = Cli::command();
    let mut script = Vec::new();
    clap_complete::generate(args.shell, &mut cmd, NAME, &mut script);
    let mut script = String::from_utf8(script).context("the completion script is not UTF-8")?;
    if args.shell == clap_complete::Shell::Bash {
        script = script.replace(BASH_MISSPELT_STATE, BASH_STATE);
    }
    print(&script)
}

/// clap_complete's bash script (4.6) spells the state of a subcommand of a program with a
/// hyphen in its name two ways: `stewart__sweep__subcmd__inspect` where it walks the words,
/// `stewart__subcmd__sweep__subcmd__inspect` in the arms that list the subcommand's flags,
/// so that no subcommand's flag would complete (clap-rs/clap#6421). The arms are respelt as
/// the walk spells them (a no-op once clap_complete agrees with itself); the test completes
/// a subcommand's flags in a real bash.
const BASH_MISSPELT_STATE: &str = "stewart__subcmd__sweep";
const BASH_STATE: &str = "stewart__sweep";

/// Print the manual page: the sweep's synopsis, description and options, the list of the
/// subcommands, then a section for each subcommand with its synopsis, description and
/// options, and the version.
pub(crate) fn man() -> Result<()> {
    let mut cmd = Cli::command().bin_name(NAME);
    cmd.build();
    let page = Man::new(cmd.clone());
    let mut out = Vec::new();
    page.render_title(&mut out)?;
    page.render_name_section(&mut out)?;
    page.render_synopsis_section(&mut out)?;
    page.render_description_section(&mut out)?;
    page.render_options_section(&mut out)?;
    page.render_subcommands_section(&mut out)?;
    for sub in cmd.get_subcommands().filter(|s| !s.is_hide_set() && s.get_name() != "help") {
        let heading = format!("{NAME} {}", sub.get_name()).to_uppercase();
        Roff::new().control("SH", [heading.as_str()]).to_writer(&mut out)?;
        let sub_page = Man::new(sub.clone());
        out.extend(without_heading(|w| sub_page.render_synopsis_section(w))?);
        out.extend(without_heading(|w| sub_page.render_description_section(w))?);
        if sub.get_arguments().any(|a| !a.is_hide_set()) {
            Roff::new().control("SS", ["Options"]).to_writer(&mut out)?;
            out.extend(without_heading(|w| sub_page.render_options_section(w))?);
        }
    }
    page.render_version_section(&mut out)?;
    print(&String::from_utf8(out).context("the manual page is not UTF-8")?)
}

/// A section rendered by clap_mangen, without its `.SH` line (a subcommand's parts go under
/// the subcommand's own heading).
fn without_heading(render: impl FnOnce(&mut Vec<u8>) -> io::Result<()>) -> Result<Vec<u8>> {
    let mut section = Vec::new();
    render(&mut section)?;
    let text = String::from_utf8(section).context("the manual page is not UTF-8")?;
    let body = match text.split_once('\n') {
        Some((first, rest)) if first.starts_with(".SH ") => rest.to_owned(),
        _ => text,
    };
    Ok(body.into_bytes())
}
