//! Volume-averaged finite-volume gas solver (seed §2.2, eqs. 3–5; PISO, §2.4).
//!
//! Will hold: a structured Cartesian grid (pseudo-2D and 3D), the gas state, boundary
//! patches (walls, inlets, outlet), the PISO step with a caller-supplied porosity field and
//! semi-implicit interphase momentum exchange, and sparse pressure solves through faer.
