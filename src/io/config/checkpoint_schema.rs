//! `[checkpoint]`: when a run writes its checkpoints, how many it keeps and where
//! (docs/checkpoints.md, "Config").

use super::reader::{integer, quantity, string, Ctx, Range, Section};
use super::schema::opt;
use crate::io::units::Kind;
use std::path::PathBuf;
use toml::Value;

/// When checkpoints are written.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CheckpointEvery {
    /// None (no `[checkpoint]`, or neither key).
    Never,
    /// After every step `k` with `k % n == 0`.
    Steps(u64),
    /// After the first step at or past each multiple of this simulated time (time units).
    Time(f64),
}

/// How checkpoints are stored (docs/checkpoints.md).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum CheckpointFormat {
    /// The native file, `checkpoint_<step>.bolus`.
    #[default]
    Native,
    /// HDF5, `checkpoint_<step>.h5` (builds with the cargo feature `hdf5` only).
    Hdf5,
}

/// `[checkpoint]`
#[derive(Clone, Debug, PartialEq)]
pub struct CheckpointSection {
    pub every: CheckpointEvery,
    pub format: CheckpointFormat,
    /// How many checkpoints to keep (>= 1): older ones are deleted once a new one is complete.
    pub keep: usize,
    /// Where they go; `None`: `<output dir>/checkpoints`.
    pub dir: Option<PathBuf>,
}

impl Default for CheckpointSection {
    fn default() -> Self {
        CheckpointSection {
            every: CheckpointEvery::Never,
            format: CheckpointFormat::Native,
            keep: 2,
            dir: None,
        }
    }
}

impl CheckpointSection {
    /// Whether the step that went from `t_before` to `t_after` and ended as step `k` is
    /// followed by a checkpoint.
    pub fn after_step(&self, k: u64, t_before: f64, t_after: f64) -> bool {
        match self.every {
            CheckpointEvery::Never => false,
            CheckpointEvery::Steps(n) => k % n == 0,
            CheckpointEvery::Time(p) => {
                let m = |t: f64| (t / p + 1e-9).floor();
                m(t_after) > m(t_before)
            }
        }
    }
    /// The checkpoint directory of a run writing into `out`.
    pub fn dir_for(&self, out: &std::path::Path) -> PathBuf {
        self.dir.clone().unwrap_or_else(|| out.join("checkpoints"))
    }
}

pub(super) fn checkpoint_section(ctx: &mut Ctx, v: Option<&Value>) -> Option<CheckpointSection> {
    let sec = Section::new(
        ctx,
        "checkpoint",
        v,
        &["every", "every_time", "keep", "dir", "format"],
    );
    let steps = opt(ctx, &sec, "every", None, |ctx, k, v| {
        integer(ctx, k, v, Range::at_least(1.0)).map(|n| Some(n as u64))
    });
    let time = opt(ctx, &sec, "every_time", None, |ctx, k, v| {
        quantity(ctx, k, v, Kind::Time, Range::POSITIVE).map(Some)
    });
    let keep = opt(ctx, &sec, "keep", 2, |ctx, k, v| {
        integer(ctx, k, v, Range::at_least(1.0))
    });
    let dir = opt(ctx, &sec, "dir", None, |ctx, k, v| {
        let s = string(ctx, k, v, "a directory path")?;
        if s.is_empty() {
            ctx.error(k, Some(v), "must be a non-empty path");
            return None;
        }
        Some(Some(PathBuf::from(s)))
    });
    let format = opt(
        ctx,
        &sec,
        "format",
        CheckpointFormat::Native,
        |ctx, k, v| match string(ctx, k, v, "\"native\" or \"hdf5\"")? {
            "native" => Some(CheckpointFormat::Native),
            "hdf5" if cfg!(feature = "hdf5") => Some(CheckpointFormat::Hdf5),
            "hdf5" => {
                ctx.error(
                    k,
                    Some(v),
                    "this build has no HDF5: build with `cargo build --release --features hdf5` \
                     (needs `apt-get install -y libhdf5-dev pkg-config`), or use \"native\"",
                );
                None
            }
            _ => {
                ctx.error(k, Some(v), "must be \"native\" or \"hdf5\"");
                None
            }
        },
    );
    let every = match (steps?, time?) {
        (Some(_), Some(_)) => {
            ctx.error(
                &sec.key("every_time"),
                sec.get("every_time"),
                "give checkpoint.every (steps) or checkpoint.every_time (simulated time), not both",
            );
            return None;
        }
        (Some(n), None) => CheckpointEvery::Steps(n),
        (None, Some(t)) => CheckpointEvery::Time(t),
        (None, None) => CheckpointEvery::Never,
    };
    Some(CheckpointSection {
        every,
        format: format?,
        keep: keep? as usize,
        dir: dir?,
    })
}
