//! Progress bars on a terminal (indicatif): the surface stage's faces, and the volume stage's
//! tetrahedra against the prediction of the sizing field's metric volume (docs/estimate.md),
//! each with its rate and the time left. Nothing is drawn when standard error is not a
//! terminal (a log file, a pipe, a test), and the stages' summary lines are printed as before.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// A stage's bar, or nothing off a terminal.
pub struct Bar(Option<ProgressBar>);

/// Standard error is a terminal.
pub fn terminal() -> bool {
    std::io::IsTerminal::is_terminal(&std::io::stderr())
}

impl Bar {
    /// A bar of `total` units named `what` (`{pos}/{len}` in the template's words), on a
    /// terminal only.
    fn new(total: u64, template: &str) -> Bar {
        if !terminal() {
            return Bar(None);
        }
        let bar = ProgressBar::with_draw_target(Some(total.max(1)), ProgressDrawTarget::stderr_with_hz(4));
        let style = ProgressStyle::with_template(template)
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> ");
        bar.set_style(style);
        Bar(Some(bar))
    }

    /// The surface stage: `faces` faces.
    pub fn faces(faces: usize) -> Bar {
        Bar::new(faces as u64, "surface grid [{bar:40}] {pos}/{len} faces, {elapsed} ({eta} left)")
    }

    /// The volume stage: tetrahedra against `predicted`; the front's open faces as its message.
    pub fn tetrahedra(predicted: u64) -> Bar {
        Bar::new(
            predicted,
            "volume grid  [{bar:40}] {human_pos}/~{human_len} tetrahedra, {elapsed} ({eta} left), {msg}",
        )
    }

    /// `done` units made; a bar whose prediction falls short grows with them. The volume
    /// stage's count goes back where the Delaunay bulk gives up its cells next to the front
    /// and where closure re-opens a cavity: the bar shows what the grid holds.
    pub fn set(&self, done: usize) {
        if let Some(b) = &self.0 {
            let done = done as u64;
            if b.length().is_some_and(|l| done > l) {
                b.set_length(done);
            }
            b.set_position(done);
        }
    }

    /// The bar's message (after its counts).
    pub fn message(&self, text: String) {
        if let Some(b) = &self.0 {
            b.set_message(text);
        }
    }

    /// Remove the bar (the stage's summary line follows).
    pub fn finish(self) {
        if let Some(b) = self.0 {
            b.finish_and_clear();
        }
    }
}
