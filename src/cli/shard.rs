//! What `whipple run` and `whipple merge` take from the scheduler and the machine: the shard
//! (`--shard K/N`, or `auto` from Slurm's or Kubernetes' variables), the default thread count
//! (`SLURM_CPUS_PER_TASK`), the command line and host for the manifest, and `whipple merge` itself.
//! Only the CLI reads the environment.

use anyhow::{Result, bail};
use std::path::PathBuf;
use whipple::output::manifest::Host;
use whipple::run::{self, Invocation, Merged, Shard};

/// The shard of `--shard TEXT` (with `--shard-count`), reading the scheduler's variables through
/// `var` for `auto`.
pub fn shard(
    text: &str,
    count: Option<u64>,
    var: &dyn Fn(&str) -> Option<String>,
) -> Result<Shard> {
    if text == "auto" {
        return auto(count, var);
    }
    if count.is_some() {
        bail!("--shard-count is for `--shard auto`; `--shard {text}` names its count itself");
    }
    let bad = || {
        anyhow::anyhow!(
            "--shard `{text}`: expected K/N with 0 ≤ K < N (shard K of N, counted from 0, e.g. \
             `--shard 0/4` … `--shard 3/4`), or `auto`"
        )
    };
    let (k, n) = text.split_once('/').ok_or_else(bad)?;
    let (k, n): (u64, u64) = (
        k.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if n == 0 || k >= n {
        return Err(bad());
    }
    Ok(Shard { index: k, count: n })
}

/// `--shard auto`: Slurm's array task (`SLURM_ARRAY_TASK_ID` with `SLURM_ARRAY_TASK_COUNT`, or
/// `MIN`/`MAX`: K = ID − MIN), or, with `--shard-count N`, the array index itself (Slurm's or
/// Kubernetes' `JOB_COMPLETION_INDEX`), so that `sbatch --array=3,17` reruns shards 3 and 17.
fn auto(count: Option<u64>, var: &dyn Fn(&str) -> Option<String>) -> Result<Shard> {
    let num = |name: &str| -> Result<Option<u64>> {
        match var(name) {
            None => Ok(None),
            Some(v) if v.trim().is_empty() => Ok(None),
            Some(v) => match v.trim().parse() {
                Ok(n) => Ok(Some(n)),
                Err(_) => bail!("--shard auto: {name} = `{v}` is not a whole number"),
            },
        }
    };
    let id = num("SLURM_ARRAY_TASK_ID")?;
    let index = match id {
        Some(i) => i,
        None => match num("JOB_COMPLETION_INDEX")? {
            Some(i) if count.is_some() => i,
            Some(_) => bail!(
                "--shard auto: JOB_COMPLETION_INDEX is set (a Kubernetes indexed job) but not the \
                 shard count: add --shard-count N (the job's completions)"
            ),
            None => bail!(
                "--shard auto: neither SLURM_ARRAY_TASK_ID (a Slurm array job) nor \
                 JOB_COMPLETION_INDEX (a Kubernetes indexed job) is set; give the shard as \
                 --shard K/N"
            ),
        },
    };
    let shard = match count {
        Some(n) => Shard { index, count: n },
        None => {
            let min = num("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
            let n = match (num("SLURM_ARRAY_TASK_COUNT")?, num("SLURM_ARRAY_TASK_MAX")?) {
                (Some(c), max) => {
                    if max.is_some_and(|m| m.checked_sub(min).map(|d| d + 1) != Some(c)) {
                        bail!(
                            "--shard auto: the array's indices are not one range from \
                             SLURM_ARRAY_TASK_MIN to SLURM_ARRAY_TASK_MAX ({c} tasks from {min} \
                             to {}): give --shard-count N and array indices 0 to N−1 (then \
                             `sbatch --array=3,17` reruns shards 3 and 17)",
                            max.unwrap_or(0)
                        );
                    }
                    c
                }
                (None, Some(max)) => match max.checked_sub(min).and_then(|d| d.checked_add(1)) {
                    Some(n) => n,
                    None => bail!(
                        "--shard auto: SLURM_ARRAY_TASK_MAX {max} with SLURM_ARRAY_TASK_MIN {min} \
                         gives no shard count: add --shard-count N"
                    ),
                },
                (None, None) => bail!(
                    "--shard auto: SLURM_ARRAY_TASK_ID is set but neither SLURM_ARRAY_TASK_COUNT \
                     nor SLURM_ARRAY_TASK_MAX: add --shard-count N"
                ),
            };
            if index < min {
                bail!(
                    "--shard auto: SLURM_ARRAY_TASK_ID {index} is below SLURM_ARRAY_TASK_MIN {min}"
                );
            }
            Shard {
                index: index - min,
                count: n,
            }
        }
    };
    if shard.count == 0 || shard.index >= shard.count {
        bail!(
            "--shard auto: the array index {index} gives shard {} of {}, which does not exist \
             (shards are 0 to N−1): check --shard-count and the job's --array",
            shard.index,
            shard.count
        );
    }
    Ok(shard)
}

/// The default number of worker threads: `SLURM_CPUS_PER_TASK` when set (a node shared with other
/// jobs), else every core (0 to rayon).
pub fn default_threads(var: &dyn Fn(&str) -> Option<String>) -> usize {
    var("SLURM_CPUS_PER_TASK")
        .and_then(|v| v.trim().parse::<usize>().ok())
        .filter(|&n| (1..=4096).contains(&n))
        .unwrap_or(0)
}

/// The process's environment, for [`shard`] and [`default_threads`].
pub fn env_var(name: &str) -> Option<String> {
    std::env::var(name).ok()
}

/// The command line and this machine, for the manifest.
pub fn invocation() -> Invocation {
    Invocation {
        command: std::env::args().collect(),
        host: Host {
            name: hostname(),
            cores: std::thread::available_parallelism().map_or(0, |n| n.get()),
        },
    }
}

fn hostname() -> String {
    let mut buf = [0u8; 256];
    // SAFETY: the buffer is as long as the length given.
    let ok = unsafe { libc::gethostname(buf.as_mut_ptr().cast(), buf.len()) } == 0;
    let end = buf.iter().position(|&b| b == 0).unwrap_or(buf.len());
    if ok {
        String::from_utf8_lossy(&buf[..end]).into_owned()
    } else {
        String::new()
    }
}

#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// The results folder to write (the merged manifest, and the single tables of a study in the
    /// `files` layout)
    out: PathBuf,
    /// The shards' results folders [default: OUT, where shards that shared one folder wrote]
    dirs: Vec<PathBuf>,
    /// The TTF font for the study's [[plot]] pictures [default: the embedded DejaVu Sans]
    #[arg(long)]
    font: Option<PathBuf>,
    /// No summary (errors are still printed)
    #[arg(short = 'q', long)]
    quiet: bool,
}

/// `whipple merge`.
pub fn merge(args: MergeArgs) -> Result<()> {
    super::signals::catch_signals();
    let stop = super::signals::stop_asked;
    let merged = match run::merge_until(&args.out, &args.dirs, &invocation(), &stop) {
        Err(e @ run::MergeError::Stopped { .. }) => {
            return Err(super::signals::Interrupted::new(format!(
                "{}: interrupted: {e}",
                args.out.display()
            ))
            .into());
        }
        r => r?,
    };
    let out = args.out.display();
    match merged {
        Merged::UpToDate(m) => {
            if !args.quiet {
                eprintln!(
                    "{out}: up to date: it holds the merged results of this study ({} designs)",
                    m.designs
                );
            }
        }
        Merged::Merged(m) => {
            if m.layout == "files"
                && !m.design_columns.is_empty()
                && let Some(message) = super::plot::draw_plots_of(
                    &args.out,
                    args.font.as_deref(),
                    args.quiet,
                    &stop,
                    &mut Vec::new(),
                )
            {
                return Err(super::signals::Interrupted::new(message).into());
            }
            if !args.quiet {
                eprintln!(
                    "{out}: merged {} shards: {} designs ({} ok, {} invalid, {} failed), {} \
                     files, {} layout; {:.1} s of CPU over {} sessions",
                    m.shards.len(),
                    m.designs,
                    m.status.ok,
                    m.status.invalid,
                    m.status.failed,
                    m.table_files.len(),
                    m.layout,
                    m.cpu_seconds,
                    m.sessions
                );
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vars<'a>(v: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
        move |name| {
            v.iter()
                .find(|(n, _)| *n == name)
                .map(|(_, x)| x.to_string())
        }
    }

    #[test]
    fn explicit_shards_and_their_errors() {
        let none = vars(&[]);
        assert_eq!(
            shard("2/4", None, &none).unwrap(),
            Shard { index: 2, count: 4 }
        );
        for bad in ["4/4", "1/0", "x/2", "3", "-1/2", "1/2/3"] {
            assert!(shard(bad, None, &none).is_err(), "{bad}");
        }
        assert!(shard("1/2", Some(2), &none).is_err());
    }

    #[test]
    fn auto_reads_slurm_and_kubernetes() {
        let s = |v: &[(&str, &str)], n| shard("auto", n, &vars(v));
        let slurm = [
            ("SLURM_ARRAY_TASK_ID", "5"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
            ("SLURM_ARRAY_TASK_MAX", "8"),
            ("SLURM_ARRAY_TASK_COUNT", "8"),
        ];
        assert_eq!(s(&slurm, None).unwrap(), Shard { index: 4, count: 8 });
        assert_eq!(s(&slurm[..3], None).unwrap(), Shard { index: 4, count: 8 });
        // A rerun of chosen indices: the count given, the index taken as it is.
        let rerun = [
            ("SLURM_ARRAY_TASK_ID", "17"),
            ("SLURM_ARRAY_TASK_MIN", "3"),
            ("SLURM_ARRAY_TASK_MAX", "17"),
            ("SLURM_ARRAY_TASK_COUNT", "2"),
        ];
        assert!(s(&rerun, None).is_err());
        assert_eq!(
            s(&rerun, Some(64)).unwrap(),
            Shard {
                index: 17,
                count: 64
            }
        );
        assert!(s(&rerun, Some(10)).is_err());
        let k8s = [("JOB_COMPLETION_INDEX", "3")];
        assert_eq!(s(&k8s, Some(4)).unwrap(), Shard { index: 3, count: 4 });
        assert!(s(&k8s, None).is_err());
        assert!(s(&[], None).is_err());
        assert!(s(&[("SLURM_ARRAY_TASK_ID", "x")], Some(2)).is_err());
        // MAX = 2^64 - 1 overflowed the count (a panic in debug builds).
        let huge = [
            ("SLURM_ARRAY_TASK_ID", "1"),
            ("SLURM_ARRAY_TASK_MAX", "18446744073709551615"),
        ];
        assert!(s(&huge, None).is_err());
    }

    #[test]
    fn threads_follow_slurm() {
        assert_eq!(default_threads(&vars(&[("SLURM_CPUS_PER_TASK", "3")])), 3);
        assert_eq!(default_threads(&vars(&[("SLURM_CPUS_PER_TASK", "")])), 0);
        assert_eq!(default_threads(&vars(&[])), 0);
        // Beyond --threads' limit of 4096 (100000 threads never got going): every core.
        assert_eq!(
            default_threads(&vars(&[("SLURM_CPUS_PER_TASK", "100000")])),
            0
        );
    }
}
