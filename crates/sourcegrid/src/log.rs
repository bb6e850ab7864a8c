//! What the command line prints as it works: the pipeline's `tracing` events — each stage's
//! summary line and the model's notes at `info`, warnings at `warn` — written to standard error
//! as sourcegrid's plain lines (`warning: …` for a warning), without timestamps or targets.
//!
//! The level is `--log-level` (error, warn, info, debug or trace; default info), or `RUST_LOG`
//! (any `tracing` filter, e.g. `RUST_LOG=warn` or `RUST_LOG=sourcegrid=debug`) when the flag is
//! not given. A library caller (the Python module) installs no subscriber: the pipeline is quiet
//! there unless it installs one.

use std::fmt;

use tracing::{Event, Level, Subscriber};
use tracing_subscriber::fmt::format::{FormatEvent, FormatFields, Writer};
use tracing_subscriber::fmt::FmtContext;
use tracing_subscriber::registry::LookupSpan;
use tracing_subscriber::EnvFilter;

/// The levels `--log-level` takes.
pub const LEVELS: [&str; 5] = ["error", "warn", "info", "debug", "trace"];

/// sourcegrid's line format: the message alone, after `warning: ` or `error: ` at those levels.
struct Lines;

impl<S, N> FormatEvent<S, N> for Lines
where
    S: Subscriber + for<'a> LookupSpan<'a>,
    N: for<'a> FormatFields<'a> + 'static,
{
    fn format_event(&self, ctx: &FmtContext<'_, S, N>, mut writer: Writer<'_>, event: &Event<'_>) -> fmt::Result {
        match *event.metadata().level() {
            Level::ERROR => write!(writer, "error: ")?,
            Level::WARN => write!(writer, "warning: ")?,
            _ => {}
        }
        ctx.field_format().format_fields(writer.by_ref(), event)?;
        writeln!(writer)
    }
}

/// Print the pipeline's events at `level` (one of [`LEVELS`]), or as `RUST_LOG` says when no
/// level is given (info when neither is).
pub fn init(level: Option<&str>) {
    let filter = match level {
        Some(l) => EnvFilter::new(l),
        None => EnvFilter::try_from_default_env().unwrap_or_else(|_| EnvFilter::new("info")),
    };
    let _ =
        tracing_subscriber::fmt().with_env_filter(filter).with_writer(std::io::stderr).event_format(Lines).try_init();
}
