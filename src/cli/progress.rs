//! The progress bar of `whipple run`, on stderr; hidden when stderr is not a terminal or with
//! `--quiet` (as hyperfine's `get_progress_bar`).

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressState, ProgressStyle};
use std::io::IsTerminal;

/// A bar over `total` designs starting at `done`, or a hidden one.
pub fn bar(total: u64, done: u64, quiet: bool) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
    let style = ProgressStyle::with_template(
        "{bar:40.cyan/blue} {human_pos}/{human_len} designs  {rate:>16}  ETA {eta}",
    )
    .unwrap_or_else(|_| ProgressStyle::default_bar())
    .with_key("rate", |s: &ProgressState, w: &mut dyn std::fmt::Write| {
        let _ = write!(w, "{:.0} designs/s", s.per_sec());
    });
    bar.set_style(style);
    bar.set_position(done);
    bar.reset_eta();
    bar
}
