//! The recording flags shared by `run`, `modes`, `map`, `sweep`, `correlate` and `update`.

use std::path::PathBuf;

use super::Failure;
use crate::{
    record::{self, Sink},
    scenario::PoseSpec,
};

#[derive(Debug, Clone, Default, clap::Args)]
pub struct RecordArgs {
    /// Save the Rerun recording to PATH [default: logs/<scenario>-psi..-theta..-z...rrd, with -2,
    /// -3, ... added rather than replace an earlier one].
    #[arg(long, value_name = "PATH", conflicts_with_all = ["no_rrd", "connect", "spawn"])]
    pub rrd: Option<PathBuf>,
    /// Make no recording.
    #[arg(long, conflicts_with_all = ["connect", "spawn"])]
    pub no_rrd: bool,
    /// Stream the recording to a running viewer instead (its gRPC URL, or the default local one).
    #[arg(long, value_name = "URL", num_args = 0..=1, default_missing_value = "", conflicts_with = "spawn")]
    pub connect: Option<String>,
    /// Spawn a Rerun viewer (`rerun` on PATH) and stream the recording to it.
    #[arg(long)]
    pub spawn: bool,
    /// Let --rrd replace a file that exists (with `modes`, --export too).
    #[arg(long)]
    pub force: bool,
}

impl RecordArgs {
    /// Where to record, checked before any work is done (an existing --rrd file without
    /// --force is bad input).
    pub fn sink(&self, scenario: &str, pose: &PoseSpec) -> Result<Option<Sink>, Failure> {
        self.sink_or(|| record::default_path(scenario, pose.psi_deg, pose.theta_deg, pose.z_mm))
    }

    /// As [`Self::sink`], with the default file `default` when no flag says otherwise
    /// (`None`: no recording unless a flag asks for one).
    pub fn sink_or(&self, default: impl FnOnce() -> PathBuf) -> Result<Option<Sink>, Failure> {
        if self.no_rrd {
            return Ok(None);
        }
        if self.spawn {
            return Ok(Some(Sink::Spawn));
        }
        if let Some(url) = &self.connect {
            return Ok(Some(Sink::Connect((!url.is_empty()).then(|| url.clone()))));
        }
        let path = match &self.rrd {
            Some(p) => {
                record::check_path(p, self.force)
                    .map_err(|e| Failure::input(anyhow::anyhow!(e)))?;
                if let Some(parent) = p
                    .parent()
                    .filter(|d| !d.as_os_str().is_empty() && !d.is_dir())
                {
                    return Err(Failure::input(anyhow::anyhow!(
                        "--rrd = {}: not allowed: its folder {} does not exist",
                        p.display(),
                        parent.display()
                    )));
                }
                p.clone()
            }
            None => {
                let p = default();
                if let Some(dir) = p.parent() {
                    std::fs::create_dir_all(dir).map_err(|e| {
                        Failure::input(anyhow::anyhow!("creating {}: {e}", dir.display()))
                    })?;
                }
                p
            }
        };
        Ok(Some(Sink::File(path)))
    }
}

/// Open the sink, record with `f`, flush and close; say where the recording went.
pub fn record_with(
    sink: Option<Sink>,
    name: &str,
    f: impl FnOnce(&crate::record::sdk::RecordingStream) -> anyhow::Result<()>,
) -> Result<(), Failure> {
    let Some(sink) = sink else { return Ok(()) };
    // A viewer that cannot be started or reached is what the flags asked for: bad input. A
    // file that cannot be written after its folder was checked is not.
    let classify = |e: anyhow::Error| match sink {
        Sink::File(_) => Failure::internal(e),
        Sink::Connect(_) => Failure::input(e.context("--connect")),
        Sink::Spawn => Failure::input(e.context("--spawn")),
    };
    let rec = record::open(&sink, name).map_err(classify)?;
    f(&rec).map_err(classify)?;
    rec.flush_blocking()
        .map_err(|e| classify(anyhow::anyhow!("{e}")))?;
    drop(rec);
    match sink {
        Sink::File(p) => eprintln!("recording: {}", p.display()),
        Sink::Connect(_) | Sink::Spawn => eprintln!("recording streamed to the viewer"),
    }
    Ok(())
}
