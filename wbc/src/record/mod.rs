//! Rerun recordings of control ticks (feature `record`), usable from any control loop: open a
//! [`Recorder`] on a file or a viewer, then call [`Recorder::log_tick`] after each
//! [`crate::Controller::step`] (never inside the control path).
//!
//! Layout: timelines `sim_time` (seconds) and `tick`; `world/robot/<link>` transforms with the
//! URDF's visual primitives; `world/com`, `world/capture_point`, `world/support_polygon`;
//! `world/contacts/<point>` (QP) and `world/contacts_sim/<point>` (plant) force arrows;
//! `world/push`; with stepping, `world/steps/planned`, `world/steps/reach`,
//! `world/steps/swing_reference` and `world/steps/landed`; time series under `plots/` (QP time, iterations and path, torques and their
//! limits, task errors, plant versus prediction, energy). A default blueprint places the 3-D
//! scene beside a grid of the plots.
//!
//! ```no_run
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! # let urdf = include_str!("../../../robots/biped/biped.urdf");
//! # let model = dynamics::Model::from_urdf_str(urdf, dynamics::BuildOptions { floating_base: true })?;
//! # let mut ctrl = wbc::Controller::new(model.clone(), wbc::Settings::default());
//! # let (q, v) = (dynamics::neutral(&model), nalgebra::DVector::zeros(model.nv));
//! use wbc::record::{Recorder, TickFrame};
//! let mut recorder = Recorder::create("my_robot.rrd", &model, urdf)?;
//! for tick in 0..1000 {
//!     ctrl.step(q.as_slice(), v.as_slice())?;
//!     recorder.log_tick(&TickFrame::of_controller(tick, tick as f64 * 1e-3, &ctrl));
//! }
//! recorder.flush()?;
//! # Ok(())
//! # }
//! ```

pub mod ellipsoids;
mod layout;
pub use layout::Eye;
pub mod readback;
mod scene;
#[cfg(feature = "lab")]
mod steps;
mod tick;
#[cfg(feature = "lab")]
mod trial;

pub use robots::meshes::MeshSearch;
pub use tick::{PlantFrame, TickFrame};

use dynamics::Model;
use thiserror::Error;

/// Why a recording could not be written or read.
#[derive(Debug, Error)]
pub enum RecordError {
    /// The file cannot be created.
    #[error("cannot write recording '{path}': {reason}")]
    Unwritable {
        /// The file.
        path: String,
        /// The reason.
        reason: String,
    },
    /// The file cannot be read.
    #[error("recording '{path}': {reason}")]
    Io {
        /// The file.
        path: String,
        /// The reason.
        reason: String,
    },
    /// The Rerun SDK failed (a sink, a viewer connection, a decoder).
    #[error("recording '{path}': {reason}")]
    Rerun {
        /// The file or viewer.
        path: String,
        /// Rerun's error.
        reason: String,
    },
    /// The URDF text for the scene does not parse.
    #[error("recording: the URDF does not parse: {0}")]
    Urdf(String),
    /// A dynamics call failed (ellipsoid sweep).
    #[error(transparent)]
    Dynamics(#[from] dynamics::Error),
}

/// A recording being written.
pub struct Recorder {
    rec: rerun::RecordingStream,
    path: String,
    link_frames: Vec<(usize, String)>,
    tracking_named: bool,
    framed: bool,
    warnings: Vec<String>,
}

impl Recorder {
    /// Opens `path` for writing (fails at once on an unwritable path) and logs the static scene:
    /// the robot's visual geometry from its URDF text, the plot names and the default layout.
    pub fn create(path: &str, model: &Model, urdf_text: &str) -> Result<Recorder, RecordError> {
        Self::create_with_meshes(path, model, urdf_text, &MeshSearch::default())
    }

    /// [`Self::create`], drawing the URDF's mesh visuals found by `meshes`.
    pub fn create_with_meshes(
        path: &str,
        model: &Model,
        urdf_text: &str,
        meshes: &MeshSearch,
    ) -> Result<Recorder, RecordError> {
        std::fs::File::create(path).map_err(|e| RecordError::Unwritable {
            path: path.to_string(),
            reason: e.to_string(),
        })?;
        let rec = rerun::RecordingStreamBuilder::new("wbc")
            .save(path)
            .map_err(|e| rerun_error(path, e))?;
        Self::with_stream(rec, path.to_string(), model, urdf_text, meshes)
    }

    /// Streams to a viewer: spawned (`spawn`, needs `rerun` on the PATH) or a running one at
    /// `addr` (default `rerun+http://127.0.0.1:9876/proxy`).
    pub fn live(
        spawn: bool,
        addr: Option<&str>,
        model: &Model,
        urdf_text: &str,
        meshes: &MeshSearch,
    ) -> Result<Recorder, RecordError> {
        let b = rerun::RecordingStreamBuilder::new("wbc");
        let (rec, path) = if spawn {
            let rec = b.spawn().map_err(|e| RecordError::Rerun {
                path: "viewer".into(),
                reason: format!(
                    "cannot spawn the Rerun viewer (is `rerun` installed? pip install rerun-sdk==0.36.3): {e}"
                ),
            })?;
            (rec, "viewer".to_string())
        } else {
            let url = addr
                .unwrap_or("rerun+http://127.0.0.1:9876/proxy")
                .to_string();
            let rec = b
                .connect_grpc_opts(url.clone())
                .map_err(|e| rerun_error(&url, e))?;
            (rec, url)
        };
        Self::with_stream(rec, path, model, urdf_text, meshes)
    }

    fn with_stream(
        rec: rerun::RecordingStream,
        path: String,
        model: &Model,
        urdf_text: &str,
        meshes: &MeshSearch,
    ) -> Result<Recorder, RecordError> {
        let scene = scene::log_static_scene(&rec, &path, model, urdf_text, meshes)?;
        Ok(Recorder {
            rec,
            path,
            link_frames: scene.link_frames,
            tracking_named: false,
            framed: false,
            warnings: scene.warnings,
        })
    }

    /// What the static scene could not draw as the URDF asks (meshes not found).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// Where the recording goes.
    pub fn path(&self) -> &str {
        &self.path
    }

    /// Flushes everything written so far to the sink; an error means the recording is incomplete
    /// (for example a full disk): what was written before it still decodes.
    pub fn flush(&self) -> Result<(), RecordError> {
        self.rec
            .flush_blocking()
            .map_err(|e| rerun_error(&self.path, e))
    }
}

impl Drop for Recorder {
    fn drop(&mut self) {
        let _ = self.rec.flush_blocking();
    }
}

fn rerun_error(path: &str, e: impl std::fmt::Display) -> RecordError {
    RecordError::Rerun {
        path: path.to_string(),
        reason: e.to_string(),
    }
}
