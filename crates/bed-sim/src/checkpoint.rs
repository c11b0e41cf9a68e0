//! The checkpoint file: a named, versioned, checksummed postcard record of the whole
//! state of a run (the simulation and what its outputs hold), from which
//! [`resume_run`](crate::resume_run) continues bit for bit.
//!
//! Layout: `magic, version, checksum, payload`, where `payload` is the postcard bytes of
//! [`Body`] and `checksum` their FNV-1a 64 hash. The header is read first, so a file of
//! another version is named as such, and a damaged payload is refused before anything
//! is decoded from it (FNV-1a changes with any change of a single byte).

use crate::io::{io_err, write_atomic};
use crate::{SimError, SimState};
use std::path::Path;

const MAGIC: &str = "fluidbed-checkpoint";
/// 6: checksummed payload, the run's bed source, the probes' log length, the
/// time-averaged fields' sums and the ledger's tally recorded; 7: the gas state
/// optional (a scene without gas); 8: the gas state holds the lagged Cholesky
/// preconditioner's matrix values (`gas.pressure_solver`).
const VERSION: u32 = 8;

/// Where a run stands besides the simulation state: what its outputs hold.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub(crate) struct Progress {
    pub h0: f64,
    pub h_02: Option<f64>,
    pub wall_before: f64,
    /// Bytes of `pressure_drop.csv`, `diagnostics.csv` and `probes.csv` (0 without
    /// probes) at the checkpoint.
    pub csv_len: [u64; 3],
    /// `(t, file)` of the ParaView snapshots so far.
    pub particle_snapshots: Vec<(f64, String)>,
    pub gas_snapshots: Vec<(f64, String)>,
    /// Height at t = 0 of each particle, by id.
    pub initial_height: Vec<f64>,
    /// Where the packed bed came from.
    pub bed_source: String,
    /// The time-averaged fields' sums so far.
    pub averages: crate::averages::FieldAverages,
    /// What the ledger has observed so far.
    pub ledger: crate::ledger::Tally,
}

/// The leading fields of every version, read first.
#[derive(serde::Deserialize)]
struct Header {
    magic: String,
    version: u32,
}

#[derive(serde::Serialize, serde::Deserialize)]
struct File {
    magic: String,
    version: u32,
    checksum: u64,
    payload: Vec<u8>,
}

/// What a checkpoint holds.
#[derive(Debug, serde::Serialize, serde::Deserialize)]
pub(crate) struct Body {
    /// The scene as TOML (its tagged enums are not postcard-friendly).
    pub scene: String,
    pub sim: SimState,
    pub progress: Progress,
}

/// FNV-1a 64 of `bytes`.
pub(crate) fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// Writes `body` to `path` atomically.
pub(crate) fn write(path: &Path, body: &Body) -> Result<(), SimError> {
    let payload = postcard::to_allocvec(body).expect("a checkpoint serialises");
    write_atomic_with_pause(path, envelope(MAGIC, VERSION, payload))
}

/// The file bytes of `payload` under `magic` and `version`, with its checksum.
fn envelope(magic: &str, version: u32, payload: Vec<u8>) -> Vec<u8> {
    let file = File {
        magic: magic.into(),
        version,
        checksum: fnv1a(&payload),
        payload,
    };
    postcard::to_allocvec(&file).expect("a record serialises")
}

const BED_STATE_MAGIC: &str = "fluidbed-bed-state";
const BED_STATE_VERSION: u32 = 1;

/// Writes the complete DEM state of a prepared bed to `path` atomically, in the
/// checkpoint's checksummed layout.
pub(crate) fn write_bed_state(
    path: &Path,
    state: &dem_contact::WorldState,
) -> Result<(), SimError> {
    let payload = postcard::to_allocvec(state).expect("a DEM state serialises");
    write_atomic(path, envelope(BED_STATE_MAGIC, BED_STATE_VERSION, payload))
}

/// Reads and checks a state written by [`write_bed_state`].
pub(crate) fn read_bed_state(path: &Path) -> Result<dem_contact::WorldState, SimError> {
    let payload = read_payload(path, BED_STATE_MAGIC, BED_STATE_VERSION)?;
    postcard::from_bytes(&payload)
        .map_err(|e| bad_file(path, format!("not a readable bed state: {e}")))
}

fn bad_file(path: &Path, what: String) -> SimError {
    SimError::Io {
        path: path.display().to_string(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidData, what),
    }
}

/// [`write_atomic`], pausing between the write of the temporary file and the rename for
/// `FLUIDBED_TEST_CHECKPOINT_PAUSE_MS` milliseconds when that variable is set: a test
/// hook, so that a test can kill a run in the middle of a checkpoint write.
fn write_atomic_with_pause(path: &Path, bytes: Vec<u8>) -> Result<(), SimError> {
    let pause = std::env::var("FLUIDBED_TEST_CHECKPOINT_PAUSE_MS")
        .ok()
        .and_then(|v| v.parse::<u64>().ok());
    let Some(ms) = pause else {
        return write_atomic(path, bytes);
    };
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, bytes).map_err(io_err(&tmp))?;
    std::thread::sleep(std::time::Duration::from_millis(ms));
    std::fs::rename(&tmp, path).map_err(io_err(path))
}

/// Reads and checks the checkpoint at `path`: its name and version, its checksum, and
/// its decoding; an error names the file and what is wrong.
pub(crate) fn read(path: &Path) -> Result<Body, SimError> {
    let payload = read_payload(path, MAGIC, VERSION)?;
    postcard::from_bytes(&payload)
        .map_err(|e| bad_file(path, format!("not a readable checkpoint: {e}")))
}

/// The checked payload of the file at `path`, which must be a `magic` record of
/// `version` whose checksum matches.
fn read_payload(path: &Path, magic: &str, version: u32) -> Result<Vec<u8>, SimError> {
    let bytes = std::fs::read(path).map_err(io_err(path))?;
    let unreadable = |e: postcard::Error| bad_file(path, format!("not a readable {magic}: {e}"));
    let (head, _) = postcard::take_from_bytes::<Header>(&bytes).map_err(unreadable)?;
    if head.magic != magic || head.version != version {
        return Err(bad_file(
            path,
            format!(
                "format {} v{}, this build reads {magic} v{version}",
                head.magic, head.version
            ),
        ));
    }
    let file: File = postcard::from_bytes(&bytes).map_err(unreadable)?;
    if fnv1a(&file.payload) != file.checksum {
        return Err(bad_file(
            path,
            "damaged: its checksum does not match its contents (nothing was changed; resume from an intact copy or start the run again)".into(),
        ));
    }
    Ok(file.payload)
}
