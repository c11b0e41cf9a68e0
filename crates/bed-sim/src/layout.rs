//! The files a run writes into its folder, in one list: what makes a folder "hold a
//! run", and what `--force` may remove.

use crate::SimError;
use std::path::Path;

/// The scene of the run, written first (TOML).
pub const SCENE: &str = "scene.toml";
/// `t_s,dp_pa` every fluid step.
pub const PRESSURE_DROP: &str = "pressure_drop.csv";
/// `t_s,dp_pa,bed_height_m,kinetic_energy_j,mass_residual,particles_outside_grid` every
/// `output.diagnostics_every` steps.
pub const DIAGNOSTICS: &str = "diagnostics.csv";
/// The gas probes' samples (`output.probes`), when the scene has any.
pub const PROBES: &str = "probes.csv";
/// `t_s` and each species' mean particle height, beside `diagnostics.csv`, when the
/// scene has several species.
pub const SPECIES: &str = "species.csv";
/// The checkpoint `fluidbed run --resume` continues from.
pub const CHECKPOINT: &str = "checkpoint.bin";
/// The particles at the end.
pub const FINAL_PARTICLES: &str = "final_particles.csv";
/// Statistics and the scene, at the end.
pub const SUMMARY: &str = "summary.json";
/// ParaView collections and their snapshots.
pub const PARTICLES_PVD: &str = "particles.pvd";
/// ParaView collection of the gas snapshots.
pub const GAS_PVD: &str = "gas.pvd";
/// The time-averaged fields of the statistics window, at the end.
pub const AVERAGES: &str = "averages.vti";
/// Folder of the snapshots.
pub const VTK_DIR: &str = "vtk";
/// `fluidbed report`'s Markdown and its plots.
pub const REPORT_MD: &str = "report.md";
/// Folder of the report's plots.
pub const REPORT_DIR: &str = "report";

/// Every file or folder a run (or its report) may leave, including the temporary
/// files of atomic writes.
pub const RUN_FILES: [&str; 23] = [
    SCENE,
    PRESSURE_DROP,
    DIAGNOSTICS,
    PROBES,
    SPECIES,
    CHECKPOINT,
    "checkpoint.tmp",
    FINAL_PARTICLES,
    "final_particles.tmp",
    SUMMARY,
    "summary.tmp",
    PARTICLES_PVD,
    GAS_PVD,
    VTK_DIR,
    AVERAGES,
    "averages.tmp",
    REPORT_MD,
    REPORT_DIR,
    crate::defluidization::PLAN_FILE,
    "defluidize.tmp",
    crate::defluidization::CURVE_CSV,
    "defluidization.tmp",
    crate::defluidization::CURVE_PNG,
];

/// The first file of a run found in `dir`, if any: such a folder holds a run (perhaps
/// one killed before its first checkpoint).
#[must_use]
pub fn run_file_in(dir: &Path) -> Option<&'static str> {
    RUN_FILES.into_iter().find(|f| dir.join(f).exists())
}

/// Makes `dir` ready for a fresh run: creates it, refuses a path that is a file, and
/// refuses a folder holding a run unless `force`, in which case the run's files (and
/// only those) are removed first.
pub fn prepare_out_dir(dir: &Path, force: bool) -> Result<(), SimError> {
    let folder_err = |why: String| SimError::RunFolder {
        path: dir.display().to_string(),
        why,
    };
    if dir.exists() && !dir.is_dir() {
        return Err(folder_err("is a file, not a folder".into()));
    }
    if let Some(f) = run_file_in(dir) {
        if !force {
            return Err(folder_err(format!(
                "already holds a run ({f}); use --force to overwrite it, or --resume {} to continue it",
                dir.display()
            )));
        }
        for f in RUN_FILES {
            let p = dir.join(f);
            let gone = if p.is_dir() {
                std::fs::remove_dir_all(&p)
            } else {
                std::fs::remove_file(&p)
            };
            match gone {
                Ok(()) => {}
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                Err(source) => {
                    return Err(SimError::Io {
                        path: p.display().to_string(),
                        source,
                    });
                }
            }
        }
    }
    std::fs::create_dir_all(dir).map_err(crate::io::io_err(dir))
}
