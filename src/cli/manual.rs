//! `whipple completions SHELL` and `whipple man [COMMAND…]`: the shell completion scripts
//! (clap_complete) and the roff man pages (clap_mangen) of the command line, made from its clap
//! definition, so they cannot disagree with `--help`.

use anyhow::{Context, Result, bail};
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct CompletionsArgs {
    /// The shell: the script for it is printed on standard output (bash: `source <(whipple
    /// completions bash)`, or save it as ~/.local/share/bash-completion/completions/whipple; zsh: save
    /// it as _whipple in a folder of $fpath; fish: ~/.config/fish/completions/whipple.fish)
    #[arg(value_enum)]
    shell: clap_complete::Shell,
}

#[derive(Debug, clap::Args)]
pub struct ManArgs {
    /// The command whose page to print, e.g. `run`, or `plot eig` [default: whipple itself, which lists
    /// the commands]
    command: Vec<String>,
    /// Write every page (whipple.1, whipple-run.1, whipple-plot-eig.1, …) into this folder instead of
    /// printing one on standard output
    #[arg(long, value_name = "DIR", conflicts_with = "command")]
    dir: Option<PathBuf>,
}

/// Prints the completion script of `cmd` for the shell.
pub fn completions(mut cmd: clap::Command, args: CompletionsArgs) -> Result<()> {
    let mut script = Vec::new();
    clap_complete::generate(args.shell, &mut cmd, "whipple", &mut script);
    super::out(&String::from_utf8_lossy(&script))
}

/// Prints the man page of `cmd` or of one of its commands, or writes them all into `--dir`.
pub fn man(cmd: clap::Command, args: ManArgs) -> Result<()> {
    let mut cmd = cmd.disable_help_subcommand(true);
    cmd.build();
    if let Some(dir) = &args.dir {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot make the folder {}", dir.display()))?;
        return clap_mangen::generate_to(cmd, dir)
            .with_context(|| format!("writing the man pages into {}", dir.display()));
    }
    let mut page = &cmd;
    let mut path = vec!["whipple".to_string()];
    for name in &args.command {
        let names: Vec<&str> = page.get_subcommands().map(|c| c.get_name()).collect();
        let Some(sub) = page.find_subcommand(name) else {
            if names.is_empty() {
                bail!(
                    "`whipple man {}`: `{}` has no commands of its own",
                    args.command.join(" "),
                    path.join(" ")
                );
            }
            bail!(
                "`whipple man {}`: `{}` has no command `{name}`; its commands are {}",
                args.command.join(" "),
                path.join(" "),
                names.join(", ")
            );
        };
        path.push(name.clone());
        page = sub;
    }
    let mut roff = Vec::new();
    let source = format!("whipple {}", cmd.get_version().unwrap_or_default());
    clap_mangen::Man::new(page.clone())
        .source(source)
        .render(&mut roff)
        .context("rendering the man page")?;
    super::out(&String::from_utf8_lossy(&roff))
}
