//! Small beds shared by the integration tests: the seed's particles in a 6 cm wide,
//! 0.3 m high bed of 6 × 15 gas cells (10 × 20 mm), quick to prepare and to run.

#![allow(dead_code)]

use bed_sim::{Dimension, InletSpec, Par, Particles, Scene, Simulation};

/// `cols × rows` of the seed's 4 mm spheres on a 5 mm lattice from the floor up (rows
/// at the columns' spacing), in a 0.06 × 0.3 × 0.004 m bed of 6 × 15 cells, with the
/// seed's scene otherwise (its inlet lies outside this bed: a test sets its own).
pub fn small_bed(cols: usize, rows: usize) -> Scene {
    let mut s = Scene::default();
    s.bed.width = 0.06;
    s.bed.height = 0.3;
    s.grid.nx = 6;
    s.grid.ny = 15;
    s.particles.nx = cols;
    s.particles.ny = rows;
    s.particles.spacing_y = None;
    s
}

/// [`small_bed`] with a 10 mm jet of `jet` m/s in the middle of the floor.
pub fn small_jet_bed(cols: usize, rows: usize, jet: f64) -> Scene {
    let mut s = small_bed(cols, rows);
    s.inlets = vec![InletSpec::constant(0.025, 0.035, jet)];
    s
}

/// A 30 × 150 × 30 mm column on 10 mm cubic gas cells (3 × 15 × 3), a 6 × 8 × 6 lattice
/// of the seed's 4 mm, 2700 kg/m³ spheres at 5 mm from the floor up (288 particles, 3D
/// DEM), with `inlet`; 0.1 s, statistics from 0.
pub fn column_3d(inlet: InletSpec) -> Scene {
    let mut s = Scene::default();
    s.bed.width = 0.03;
    s.bed.height = 0.15;
    s.bed.thickness = 0.03;
    s.grid.nx = 3;
    s.grid.ny = 15;
    s.grid.nz = 3;
    s.dem.dimension = Dimension::Spatial;
    s.particles.nx = 6;
    s.particles.ny = 8;
    s.particles.nz = 6;
    s.particles.spacing_y = None;
    s.inlets = vec![inlet];
    s.time.t_end = 0.1;
    s.time.t_startup = 0.0;
    s
}

/// The particles, in id order, after `steps` coupled fluid steps from the scene's
/// start fill.
pub fn after_steps(scene: &Scene, steps: usize) -> Particles {
    let fill = scene.initial_fill().unwrap();
    let mut sim = Simulation::try_new(scene, fill.particles, Par::Seq).unwrap();
    for _ in 0..steps {
        sim.step().unwrap();
    }
    bed_sim::in_id_order(sim.world().particles())
}
