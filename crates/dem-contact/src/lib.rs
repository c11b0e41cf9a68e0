//! Soft-sphere discrete element method (seed §2.1, eqs. 1–2; Cundall & Strack 1979).
//!
//! Will hold: particles as structure of arrays, the spring–slider–dashpot contact laws
//! (`linear`, `hertz-mindlin`), massive walls, an O(N) linked-cell neighbour grid with a
//! Verlet skin, first- and second-order integrators, planar and 3D modes, and a
//! per-particle external force input (the gas drag).
